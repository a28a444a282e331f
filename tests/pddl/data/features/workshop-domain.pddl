; Disjunctions over static facts, as in assembly: a part goes into a whole if it is one
; of its parts or a temporary helper part (a static `or`), a tool must be held for every
; tool the whole needs (a `forall`-`imply`, relaxed to true), and a whole is done when no
; part is missing (a conditional effect under a negated `exists`). Helpers come out again
; in an order; the `or` of `remove` has a dynamic negation in one part.
(define (domain workshop)
  (:requirements :adl)
  (:types piece tool - object)
  (:predicates (free ?x - object)
               (done ?w - piece)
               (needs ?w - piece ?t - tool)
               (held ?t - tool ?w - piece)
               (fitted ?p ?w - piece)
               (part ?p ?w - piece)
               (helper ?p ?w - piece)
               (before ?p ?q ?w - piece)
               (after ?p ?q ?w - piece))
  (:action take
    :parameters (?t - tool ?w - piece)
    :precondition (free ?t)
    :effect (and (not (free ?t)) (held ?t ?w)))
  (:action put-back
    :parameters (?t - tool ?w - piece)
    :precondition (held ?t ?w)
    :effect (and (not (held ?t ?w)) (free ?t)))
  (:action fit
    :parameters (?p ?w - piece)
    :precondition (and (forall (?t - tool) (imply (needs ?w ?t) (held ?t ?w)))
                       (or (part ?p ?w) (helper ?p ?w))
                       (free ?p)
                       (forall (?q - piece) (imply (before ?q ?p ?w) (fitted ?q ?w))))
    :effect (and (fitted ?p ?w)
                 (not (free ?p))
                 (when (not (exists (?q - piece)
                              (and (part ?q ?w) (not (= ?q ?p)) (not (fitted ?q ?w)))))
                       (and (done ?w) (free ?w)))))
  (:action unfit
    :parameters (?p ?w - piece)
    :precondition (and (fitted ?p ?w)
                       (or (and (helper ?p ?w)
                                (forall (?q - piece) (imply (after ?q ?p ?w) (fitted ?q ?w))))
                           (and (part ?p ?w)
                                (not (exists (?q - piece)
                                       (and (before ?q ?p ?w) (fitted ?q ?w)))))))
    :effect (and (not (fitted ?p ?w)) (free ?p)
                 (when (not (exists (?q - piece) (and (part ?q ?w) (not (fitted ?q ?w)))))
                       (and (done ?w) (free ?w))))))
