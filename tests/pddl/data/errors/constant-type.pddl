; expect: constant-type.pddl:7:46: object 'table' of type 'furniture' where 'cup' is expected in action 'fill'
(define (domain d)
  (:requirements :typing)
  (:types cup furniture)
  (:constants table - furniture)
  (:predicates (full ?c - cup))
  (:action fill :parameters () :effect (full table)))
