; expect: problem-wrong-domain.pddl:2:30: problem is for domain 'blocks', not 'fetch'
(define (problem p) (:domain blocks))
