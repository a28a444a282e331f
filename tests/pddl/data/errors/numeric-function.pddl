; expect: numeric-function.pddl:3:27: numeric function 'fuel' is not supported (declare '- TYPE')
(define (domain d)
  (:functions (fuel ?x) - number))
