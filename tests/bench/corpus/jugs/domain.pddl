; A look-alike of a pouring domain, written for refplan's corpus test: jugs hold one
; liquid at a time, as an object fluent. Relaxed reachability alone offers
; (decant j1 j1 water), a jug poured into itself.
(define (domain jugs)
  (:requirements :strips :typing :object-fluents :equality)
  (:types jug liquid - object)
  (:constants nothing - liquid)
  (:functions (holds ?j - jug) - liquid)
  (:action decant
    :parameters (?from - jug ?to - jug ?l - liquid)
    :precondition (and (= (holds ?from) ?l) (not (= ?l nothing)) (= (holds ?to) nothing))
    :effect (and (assign (holds ?to) ?l) (assign (holds ?from) nothing)))
  (:action fill
    :parameters (?j - jug ?l - liquid)
    :precondition (and (= (holds ?j) nothing) (not (= ?l nothing)))
    :effect (assign (holds ?j) ?l)))
