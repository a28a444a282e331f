; HERB's table clearing (seed 001) for planning everything up front with Fast Downward:
; the same geometry as the HPN theory (services/tableclear), discretised by the problem
; writer (services/tableclear/problem.py) into places, stations and static relations.
;
;   place     a cup's pose on the table, a tray slot, or where the hand is at the start
;   (blocks ?b ?c)   ?b stands in the corridor the hand sweeps to grasp ?c
;   (slot-open ?s)   the next slot to fill: slots fill farthest first (next-slot chains
;                    them), so a place never blocks a slot still to fill
;   costs     millimetres: the hand's path in the table frame plus the lift at each grasp
;             and place (arm-cost), the base's travel between stations (base-cost)

(define (domain tableclear)
  (:requirements :strips :typing :negative-preconditions :universal-preconditions :action-costs)

  (:types cup place station)

  (:predicates
    (cup-at ?c - cup ?p - place)
    (on-table ?c - cup)
    (on-tray ?c - cup)
    (holding ?c - cup)
    (hand-empty)
    (ee-at ?p - place)
    (base-at ?s - station)
    (reaches ?s - station ?p - place)
    (blocks ?b - cup ?c - cup)
    (slot-open ?p - place)
    (next-slot ?p - place ?q - place))

  (:functions
    (total-cost) - number
    (arm-cost ?from - place ?to - place) - number
    (base-cost ?from - station ?to - station) - number)

  (:action move-base
    :parameters (?from - station ?to - station)
    :precondition (base-at ?from)
    :effect (and (not (base-at ?from)) (base-at ?to)
                 (increase (total-cost) (base-cost ?from ?to))))

  (:action pick
    :parameters (?c - cup ?p - place ?from - place ?s - station)
    :precondition (and (hand-empty) (on-table ?c) (cup-at ?c ?p) (ee-at ?from)
                       (base-at ?s) (reaches ?s ?p)
                       (forall (?b - cup) (imply (blocks ?b ?c) (not (on-table ?b)))))
    :effect (and (not (hand-empty)) (holding ?c) (not (on-table ?c)) (not (cup-at ?c ?p))
                 (not (ee-at ?from)) (ee-at ?p)
                 (increase (total-cost) (arm-cost ?from ?p))))

  (:action place
    :parameters (?c - cup ?slot - place ?next - place ?from - place ?s - station)
    :precondition (and (holding ?c) (slot-open ?slot) (next-slot ?slot ?next) (ee-at ?from)
                       (base-at ?s) (reaches ?s ?slot))
    :effect (and (not (holding ?c)) (hand-empty) (on-tray ?c) (cup-at ?c ?slot)
                 (not (slot-open ?slot)) (slot-open ?next)
                 (not (ee-at ?from)) (ee-at ?slot)
                 (increase (total-cost) (arm-cost ?from ?slot)))))
