; A warehouse (examples/warehouse/README.md): a mobile robot drives to a shelf, picks an item,
; drives to the conveyor and drops it there. STRIPS with typing, so pyperplan solves it.
;
; The continuous meaning of the conditions is in bindings.toml, not here:
;   (robot-at ?p)      the base at the coordinates of place ?p          -> x, y bound
;   (stopped)          the base standing                                -> v = 0
;   (item-at ?i ?p), (holding ?i), (hand-empty): no robot parameter
; drive adds (stopped) as a capability: it binds the speed only where pick or drop consumes it.
(define (domain warehouse)
  (:requirements :strips :typing)
  (:types place item - object
          shelf conveyor - place)
  (:predicates
    (robot-at ?p - place)
    (item-at ?i - item ?p - place)
    (holding ?i - item)
    (hand-empty)
    (stopped))

  (:action drive
    :parameters (?from ?to - place)
    :precondition (and (robot-at ?from))
    :effect (and (robot-at ?to) (stopped) (not (robot-at ?from))))

  (:action pick
    :parameters (?i - item ?s - shelf)
    :precondition (and (robot-at ?s) (item-at ?i ?s) (hand-empty) (stopped))
    :effect (and (holding ?i) (not (item-at ?i ?s)) (not (hand-empty))))

  (:action drop
    :parameters (?i - item ?c - conveyor)
    :precondition (and (robot-at ?c) (holding ?i) (stopped))
    :effect (and (item-at ?i ?c) (hand-empty) (not (holding ?i)))))
