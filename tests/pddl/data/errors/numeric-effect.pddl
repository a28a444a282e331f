; expect: numeric-effect.pddl:5:23: numeric effects are only supported as '(increase (total-cost) ...)' in action 'refuel'
(define (domain d)
  (:functions (fuel ?x) - number)
  (:action refuel :parameters (?x)
    :effect (increase (fuel ?x) 10)))
