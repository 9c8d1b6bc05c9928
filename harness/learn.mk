# learn bench (filled below)
