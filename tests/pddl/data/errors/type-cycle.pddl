; expect: type-cycle.pddl:3:3: type 'a' is its own ancestor
(define (domain d)
  (:types a - b b - a))
