; expect: not-define.pddl:2:1: expected '(define ...)'
(domain d)
