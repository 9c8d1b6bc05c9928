; Robot soccer (paper section IV-A): approach the ball, then dribble it to a pose in front of the
; goal. STRIPS with typing, so pyperplan solves it.
;
; Continuous meaning of the conditions (subgoal.planning.instantiate, SOCCER_MEANINGS):
;   (robot-at ?p)        robot centre at the coordinates of pose ?p          -> x, y bound
;   (robot-oriented ?p)  robot heading equals the heading of pose ?p         -> phi bound
;   (slow)               translational speed in [0, 0.3] m/s (dribbleBall can control the ball)
;   (stopped)            translational speed 0
;   (ball-at ?p)         the ball at ?p (no robot parameter)
; An effect is a capability: its continuous meaning is imposed on the executable action only when
; a causal link (or the goal) consumes it; approachBall ends slow only because dribbleBall needs it.
(define (domain soccer)
  (:requirements :strips :typing)
  (:types pose)
  (:predicates
    (robot-at ?p - pose)
    (robot-oriented ?p - pose)
    (ball-at ?p - pose)
    (slow)
    (stopped))

  (:action approachBall
    :parameters (?from ?to - pose)
    :precondition (and (robot-at ?from) (ball-at ?to))
    :effect (and (robot-at ?to) (not (robot-at ?from)) (slow) (stopped)))

  (:action dribbleBall
    :parameters (?from ?to - pose)
    :precondition (and (robot-at ?from) (ball-at ?from) (slow))
    :effect (and (robot-at ?to) (ball-at ?to) (robot-oriented ?to) (slow) (stopped)
                 (not (robot-at ?from)) (not (ball-at ?from)))))
