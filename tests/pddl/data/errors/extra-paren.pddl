; expect: extra-paren.pddl:2:41: unexpected ')' after the end of the definition
(define (domain d) (:predicates (p ?x)))))
