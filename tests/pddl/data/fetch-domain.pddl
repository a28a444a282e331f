; Fetch and carry with object fluents, after Fig. 2 of the paper: a robot approaches
; furniture, grasps transportable things and drops them elsewhere.
(define (domain fetch)
  (:requirements :typing :object-fluents :negative-preconditions :equality)
  (:types
    cup bottle - vessel          ; vessel is used here before its own declaration
    vessel - transportable
    shelf table - furniture
    furniture robot - base
    transportable base content - object)
  (:constants nowhere - base
              empty - content)
  (:predicates (arm-empty ?r - robot)
               (holding ?r - robot ?t - transportable))
  (:functions (position ?t - transportable) - base
              (at ?r - robot) - base
              (contains ?v - vessel) - content)
  (:action approach
    :parameters (?r - robot ?to - furniture)
    :precondition (not (= (at ?r) ?to))
    :effect (assign (at ?r) ?to))
  (:action grasp
    :parameters (?r - robot ?t - transportable ?f - furniture)
    :precondition (and (arm-empty ?r) (= (at ?r) ?f) (= (position ?t) ?f))
    :effect (and (not (arm-empty ?r)) (holding ?r ?t) (assign (position ?t) nowhere)))
  (:action drop
    :parameters (?r - robot ?t - transportable ?f - furniture)
    :precondition (and (holding ?r ?t) (= (at ?r) ?f))
    :effect (and (arm-empty ?r) (not (holding ?r ?t)) (assign (position ?t) ?f))))
