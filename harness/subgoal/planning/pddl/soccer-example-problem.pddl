; Anchored from a soccer belief state by subgoal.planning.anchoring.
(define (problem soccer-episode) (:domain soccer)
  (:objects ballpos goalpose startpose - pose)
  (:init
    (robot-at startpose)
    (ball-at ballpos)
    (slow)
    (stopped)
  )
  (:goal (and (robot-at goalpose) (ball-at goalpose) (robot-oriented goalpose) (stopped))))
