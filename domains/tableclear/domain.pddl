; HERB's table clearing (seed 001) for planning everything up front with Fast Downward:
; the same geometry as the HPN theory (services/tableclear), discretised by the problem
; writer (services/tableclear/problem.py) into places, stations and static relations.
;
;   place     a cup's pose on the table, a tray slot, or where the hand is at the start
;   (blocks ?b ?c)   ?b stands in the corridor the hand sweeps to grasp ?c
;   (blockers ?c ?n) ?n cups still stand in ?c's grasp corridor; a blocker lifted is
;                    crossed off by `unblock` (cost 0, (count-pred n(k) n(k-1))), and
;                    `pick` wants the count n0 (a cup on the tray in the corridor never
;                    leaves: it is counted with no `blocks` fact to cross it off)
;   (waits ?s ?c)    filling slot ?s waits for ?c to be lifted: ?c stands in the slot's
;                    place corridor, or a cup in the slot would stand in ?c's grasp
;                    corridor; (slot-waits ?s ?n) counts them down (`release`) to n0
;                    Counting instead of quantifying over blockers keeps the domain plain
;                    STRIPS: no axioms, so every search (LM-cut included) accepts it.
;   (home ?c ?p)     where the hand is when it holds ?c: the cup's pose on the table, or
;                    the hand's start for the cup held at the start
;   (rest ?p)        where the hand is when it is empty: a slot, or the hand's start
;                    (home and rest are static: they only keep the translator from
;                    grounding a pick or place from every place, which it cannot rule out)
;   (slot-open ?s)   the next slot to fill: slots fill farthest first (next-slot chains
;                    them), so a place never blocks a slot still to fill
;   costs     millimetres: the hand's path in the table frame plus the lift at each grasp
;             and place (arm-cost), the base's travel between stations (base-cost)

(define (domain tableclear)
  (:requirements :strips :typing :action-costs)

  (:types cup place station count)
  (:constants n0 - count)

  (:predicates
    (cup-at ?c - cup ?p - place)
    (on-table ?c - cup)
    (on-tray ?c - cup)
    (lifted ?c - cup)
    (holding ?c - cup)
    (hand-empty)
    (ee-at ?p - place)
    (base-at ?s - station)
    (reaches ?s - station ?p - place)
    (blocks ?b - cup ?c - cup)
    (blockers ?c - cup ?n - count)
    (count-pred ?n - count ?m - count)
    (waits ?s - place ?c - cup)
    (slot-waits ?s - place ?n - count)
    (slot-open ?p - place)
    (next-slot ?p - place ?q - place)
    (home ?c - cup ?p - place)
    (rest ?p - place))

  (:functions
    (total-cost) - number
    (arm-cost ?from - place ?to - place) - number
    (base-cost ?from - station ?to - station) - number)

  (:action move-base
    :parameters (?from - station ?to - station)
    :precondition (base-at ?from)
    :effect (and (not (base-at ?from)) (base-at ?to)
                 (increase (total-cost) (base-cost ?from ?to))))

  (:action unblock
    :parameters (?b - cup ?c - cup ?n - count ?m - count)
    :precondition (and (blocks ?b ?c) (lifted ?b) (blockers ?c ?n) (count-pred ?n ?m))
    :effect (and (not (blocks ?b ?c)) (not (blockers ?c ?n)) (blockers ?c ?m)))

  (:action release
    :parameters (?s - place ?c - cup ?n - count ?m - count)
    :precondition (and (waits ?s ?c) (lifted ?c) (slot-waits ?s ?n) (count-pred ?n ?m))
    :effect (and (not (waits ?s ?c)) (not (slot-waits ?s ?n)) (slot-waits ?s ?m)))

  (:action pick
    :parameters (?c - cup ?p - place ?from - place ?s - station)
    :precondition (and (hand-empty) (on-table ?c) (cup-at ?c ?p) (ee-at ?from)
                       (base-at ?s) (reaches ?s ?p) (blockers ?c n0) (home ?c ?p) (rest ?from))
    :effect (and (not (hand-empty)) (holding ?c) (lifted ?c) (not (on-table ?c)) (not (cup-at ?c ?p))
                 (not (ee-at ?from)) (ee-at ?p)
                 (increase (total-cost) (arm-cost ?from ?p))))

  (:action place
    :parameters (?c - cup ?slot - place ?next - place ?from - place ?s - station)
    :precondition (and (holding ?c) (slot-open ?slot) (next-slot ?slot ?next) (ee-at ?from)
                       (base-at ?s) (reaches ?s ?slot) (home ?c ?from)
                       (slot-waits ?slot n0))
    :effect (and (not (holding ?c)) (hand-empty) (on-tray ?c) (cup-at ?c ?slot)
                 (not (slot-open ?slot)) (slot-open ?next)
                 (not (ee-at ?from)) (ee-at ?slot)
                 (increase (total-cost) (arm-cost ?from ?slot)))))
