; expect: unknown-predicate.pddl:7:32: unknown predicate 'holdng' in action 'grasp' (known: at, holding)
(define (domain d)
  (:predicates (holding ?x) (at ?x))
  (:action grasp
    :parameters (?x)
    :precondition (at ?x)
    :effect (and (not (at ?x)) (holdng ?x))))
