; expect: either.pddl:3:24: 'either' types are not supported
(define (domain d)
  (:predicates (p ?x - (either a b))))
