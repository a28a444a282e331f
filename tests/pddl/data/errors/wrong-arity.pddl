; expect: wrong-arity.pddl:5:19: 'at' takes 2 arguments, got 1 in action 'go'
(define (domain d)
  (:predicates (at ?x ?y))
  (:action go :parameters (?x ?y)
    :precondition (at ?x)
    :effect (at ?y ?x)))
