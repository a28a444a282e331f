; A look-alike of the towers of Hanoi, written for refplan's corpus test: rings move
; between posts and onto larger rings. Relaxed reachability alone offers
; (shift r1 left left), a ring moved from a post onto the same post.
(define (domain towers)
  (:requirements :strips)
  (:predicates (ring ?x) (above ?x ?y) (top ?x) (larger ?x ?y))
  (:action shift
    :parameters (?r ?from ?to)
    :precondition (and (ring ?r) (larger ?to ?r) (above ?r ?from) (top ?r) (top ?to))
    :effect (and (above ?r ?to) (top ?from) (not (above ?r ?from)) (not (top ?to)))))
