; Union types everywhere: in parameters, in predicate and function declarations, as a
; function's value type, in a quantifier, and as the type of a constant (the ferry is a
; vehicle that sails and a place that vehicles and crates can be at).
(define (domain ferries)
  (:requirements :typing :object-fluents :equality :negative-preconditions
                 :existential-preconditions)
  (:types car truck - vehicle
          port island - place
          crate)
  (:constants ferry - (either vehicle place))
  (:predicates (at ?v - vehicle ?p - place)
               (road ?a ?b - place)
               (route ?a ?b - (either port island))
               (surveyed ?p - place))
  (:functions (spot ?c - crate) - (either truck place))
  (:action drive
    :parameters (?v - (either car truck) ?from ?to - place)
    :precondition (and (at ?v ?from) (road ?from ?to))
    :effect (and (not (at ?v ?from)) (at ?v ?to)))
  (:action sail
    :parameters (?from ?to - (either port island))
    :precondition (and (at ferry ?from) (route ?from ?to))
    :effect (and (not (at ferry ?from)) (at ferry ?to)))
  (:action board
    :parameters (?v - (either car truck) ?p - place)
    :precondition (and (at ?v ?p) (at ferry ?p) (not (= ?p ferry)))
    :effect (and (not (at ?v ?p)) (at ?v ferry)))
  (:action disembark
    :parameters (?v - (either car truck) ?p - (either port island))
    :precondition (and (at ?v ferry) (at ferry ?p))
    :effect (and (not (at ?v ferry)) (at ?v ?p)))
  (:action load
    :parameters (?c - crate ?t - truck ?p - place)
    :precondition (and (= (spot ?c) ?p) (at ?t ?p))
    :effect (assign (spot ?c) ?t))
  (:action unload
    :parameters (?c - crate ?t - truck ?p - place)
    :precondition (and (= (spot ?c) ?t) (at ?t ?p))
    :effect (assign (spot ?c) ?p))
  (:action survey
    :parameters (?p - (either port island))
    :precondition (exists (?v - (either car truck)) (at ?v ?p))
    :effect (surveyed ?p)))
