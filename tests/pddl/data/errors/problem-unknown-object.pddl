; expect: problem-unknown-object.pddl:4:41: unknown object 'omnibot' in :init
(define (problem p)
  (:domain fetch) (:objects omnirob - robot)
  (:init (arm-empty omnirob) (arm-empty omnibot)))
