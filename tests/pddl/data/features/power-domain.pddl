; Derived predicates: power flows from a generator along closed switches (a recursive,
; transitive axiom), a lamp is lit when powered, a room is dark when no lamp in it is lit
; (a negation of a lower stratum), and a room may be signed off when it is not dark and
; every lamp in it is lit (derived atoms in a precondition, under not and forall).
(define (domain power)
  (:requirements :typing :derived-predicates :negative-preconditions
                 :universal-preconditions :existential-preconditions)
  (:types generator switch lamp - node
          room)
  (:predicates (wire ?a ?b - node) (closed ?a ?b - node) (source ?g - generator)
               (powered ?n - node) (lit ?l - lamp) (in ?l - lamp ?r - room)
               (dark ?r - room) (signed-off ?r - room))
  (:derived (powered ?n - node) (source ?n))
  (:derived (powered ?n - node)
    (exists (?m - node) (and (powered ?m) (closed ?m ?n))))
  (:derived (lit ?l - lamp) (powered ?l))
  (:derived (dark ?r - room)
    (not (exists (?l - lamp) (and (in ?l ?r) (lit ?l)))))
  (:action close
    :parameters (?a ?b - node)
    :precondition (and (wire ?a ?b) (not (closed ?a ?b)))
    :effect (closed ?a ?b))
  (:action open
    :parameters (?a ?b - node)
    :precondition (closed ?a ?b)
    :effect (not (closed ?a ?b)))
  (:action sign-off
    :parameters (?r - room)
    :precondition (and (not (dark ?r)) (forall (?l - lamp) (imply (in ?l ?r) (lit ?l))))
    :effect (signed-off ?r)))
