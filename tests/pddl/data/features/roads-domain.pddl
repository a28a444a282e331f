; Action costs: driving costs the road's length (a static numeric fluent), loading a
; constant, unloading nothing; the cheapest delivery takes more steps than the shortest.
(define (domain roads)
  (:requirements :typing :action-costs)
  (:types city truck package)
  (:predicates (at ?t - truck ?c - city) (road ?a ?b - city)
               (in ?p - package ?t - truck) (lies ?p - package ?c - city))
  (:functions (total-cost) - number
              (road-length ?a ?b - city) - number)
  (:action drive
    :parameters (?t - truck ?a ?b - city)
    :precondition (and (at ?t ?a) (road ?a ?b))
    :effect (and (not (at ?t ?a)) (at ?t ?b) (increase (total-cost) (road-length ?a ?b))))
  (:action load
    :parameters (?p - package ?t - truck ?c - city)
    :precondition (and (lies ?p ?c) (at ?t ?c))
    :effect (and (not (lies ?p ?c)) (in ?p ?t) (increase (total-cost) 1)))
  (:action unload
    :parameters (?p - package ?t - truck ?c - city)
    :precondition (and (in ?p ?t) (at ?t ?c))
    :effect (and (not (in ?p ?t)) (lies ?p ?c))))
