# The firmware example, built against an installed libsubgoal through pkg-config:
#
#   make install PREFIX=$HOME/subgoal                      (in the repository's top folder)
#   make PKG_CONFIG_PATH=$HOME/subgoal/lib/pkgconfig run   (here)
#
# OUT names the program (the repository's `make test-install` builds it into build/).
CC         ?= cc
CFLAGS     ?= -std=c99 -Wall -Wextra -Wpedantic -Werror -O2
PKG_CONFIG ?= pkg-config
OUT        ?= firmware
MODELS     ?= ../../models

.PHONY: all run clean
all: $(OUT)

# pkg-config is asked in the recipe, so a missing installation stops the build with its message.
$(OUT): firmware.c
	@$(PKG_CONFIG) --exists subgoal || { echo "firmware: pkg-config finds no subgoal" \
	  "(make install PREFIX=..., then PKG_CONFIG_PATH=PREFIX/lib/pkgconfig)"; exit 1; }
	$(CC) $(CFLAGS) $$($(PKG_CONFIG) --cflags subgoal) firmware.c \
	  $$($(PKG_CONFIG) --libs subgoal) -o $@

run: $(OUT)
	$(abspath $(OUT)) $(MODELS)/soccer-goto_pose.sgmt $(MODELS)/soccer-dribble_ball.sgmt

clean:
	rm -f firmware
