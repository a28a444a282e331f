; expect: either-parent.pddl:3:15: 'either' is not supported as the parent of a type
(define (domain d)
  (:types a - (either b c)))
