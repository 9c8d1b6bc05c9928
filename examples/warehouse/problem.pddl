; Two items on two shelves go onto the conveyor (examples/warehouse/bindings.toml gives the
; places' coordinates, the shelves' and the conveyor's face directions and the levels' heights).
(define (problem warehouse-two-items) (:domain warehouse)
  (:objects dock - place
            shelfA shelfB - shelf
            belt - conveyor
            box1 box2 - item)
  (:init (robot-at dock) (hand-empty) (stopped)
         (item-at box1 shelfA) (item-at box2 shelfB))
  (:goal (and (item-at box1 belt) (item-at box2 belt))))
