; Kitchen (paper section IV-C): a B21-like base with one articulated arm moves cups between
; tables. STRIPS with typing, so pyperplan solves it.
;
; Continuous meaning of the conditions (subgoal.planning.instantiate, KITCHEN_MEANINGS):
;   (at ?p)         ?p a place (start, way-point): base centre at its coordinates -> x, y bound
;   (at ?t)         ?t a table: base facing the table's access edge at a distance d in
;                   [0.40, 0.80] m from it (free id d), laterally at s along the edge (free id s,
;                   within reach of the cup or spot the consumer handles); x, y affine in d, s
;   (stopped)       base speed 0 (grip and put work from a standing base)
;   (on ?c ?t) (holding ?c) (hand-empty) (connected ?a ?b): no robot parameter
; Navigation fixes the base, not the arm, so the arm posture at the end of goToPose is free.
(define (domain kitchen)
  (:requirements :strips :typing)
  (:types place cup - object
          table - place)
  (:predicates
    (at ?p - place)
    (connected ?a ?b - place)
    (on ?c - cup ?t - table)
    (holding ?c - cup)
    (hand-empty)
    (stopped))

  (:action goToPose
    :parameters (?from ?to - place)
    :precondition (and (at ?from) (connected ?from ?to))
    :effect (and (at ?to) (stopped) (not (at ?from))))

  (:action grip
    :parameters (?c - cup ?t - table)
    :precondition (and (at ?t) (stopped) (on ?c ?t) (hand-empty))
    :effect (and (holding ?c) (not (on ?c ?t)) (not (hand-empty))))

  (:action put
    :parameters (?c - cup ?t - table)
    :precondition (and (at ?t) (stopped) (holding ?c))
    :effect (and (on ?c ?t) (hand-empty) (not (holding ?c)))))
