; expect: problem-goal-type.pddl:5:49: object 's1' of type 'shelf' where 'transportable' is expected in the goal
(define (problem p)
  (:domain fetch) (:objects c1 - cup s1 - shelf)
  (:init)
  (:goal (and (= (position c1) s1) (= (position s1) c1))))
