; expect: undeclared-variable.pddl:4:55: undeclared variable '?z' in action 'go' (known: ?x, ?y)
(define (domain d)
  (:predicates (at ?x ?y))
  (:action go :parameters (?x ?y) :effect (and (at ?x ?z))))
