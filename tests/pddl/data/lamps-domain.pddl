; Conditional and universal effects, universal and existential conditions, and a
; static negative precondition (a broken switch never works).
(define (domain lamps)
  (:requirements :typing :conditional-effects :universal-preconditions
                 :existential-preconditions :negative-preconditions :equality)
  (:types lamp switch - device
          device room - object)
  (:predicates (on ?l - lamp) (in ?d - device ?r - room) (broken ?s - switch)
               (lit ?r - room))
  (:action flip
    :parameters (?s - switch ?r - room)
    :precondition (and (in ?s ?r) (not (broken ?s)))
    :effect (forall (?l - lamp)
              (when (in ?l ?r) (on ?l))))
  (:action report
    :parameters (?r - room)
    :precondition (and (exists (?l - lamp) (in ?l ?r))
                       (forall (?l - lamp) (imply (in ?l ?r) (on ?l))))
    :effect (lit ?r)))
