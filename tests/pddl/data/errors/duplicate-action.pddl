; expect: duplicate-action.pddl:4:12: duplicate action 'a'
(define (domain d)
  (:action a :parameters ())
  (:action a :parameters ()))
