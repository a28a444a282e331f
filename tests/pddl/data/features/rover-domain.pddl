; Disjunctions that unify a parameter with constants, as in folding: a rover steps to the
; cell ahead of its heading, one `or` part per direction, so each instance comes from
; exactly one part. `drive` uses tracks in either direction (`or` of the two orders; some
; tracks are laid both ways, so its parts overlap). `dig` is refused on rock or water (a
; negated static `or`) and needs the drill on sand (an `imply` with a static antecedent).
(define (domain rover)
  (:requirements :adl)
  (:types rover cell direction)
  (:constants north east south west - direction)
  (:predicates (at ?r - rover ?c - cell) (heading ?r - rover ?d - direction)
               (free ?c - cell) (above ?a ?b - cell) (left-of ?a ?b - cell)
               (clockwise ?d ?e - direction) (track ?a ?b - cell)
               (rock ?c - cell) (water ?c - cell) (sand ?c - cell)
               (drill-ready ?r - rover) (dug ?c - cell))
  (:action step
    :parameters (?r - rover ?from ?to - cell ?d - direction)
    :precondition (and (at ?r ?from) (heading ?r ?d) (free ?to)
                       (or (and (= ?d north) (above ?to ?from))
                           (and (= ?d south) (above ?from ?to))
                           (and (= ?d west) (left-of ?to ?from))
                           (and (= ?d east) (left-of ?from ?to))))
    :effect (and (not (at ?r ?from)) (at ?r ?to) (free ?from) (not (free ?to))))
  (:action turn
    :parameters (?r - rover ?d ?e - direction)
    :precondition (and (heading ?r ?d) (or (clockwise ?d ?e) (clockwise ?e ?d)))
    :effect (and (not (heading ?r ?d)) (heading ?r ?e)))
  (:action drive
    :parameters (?r - rover ?from ?to - cell)
    :precondition (and (at ?r ?from) (free ?to)
                       (or (track ?from ?to) (track ?to ?from)))
    :effect (and (not (at ?r ?from)) (at ?r ?to) (free ?from) (not (free ?to))))
  (:action charge
    :parameters (?r - rover)
    :precondition (not (drill-ready ?r))
    :effect (drill-ready ?r))
  (:action dig
    :parameters (?r - rover ?c - cell)
    :precondition (and (at ?r ?c)
                       (not (or (rock ?c) (water ?c)))
                       (imply (sand ?c) (drill-ready ?r)))
    :effect (and (dug ?c) (not (drill-ready ?r)))))
