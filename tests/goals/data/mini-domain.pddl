; A small fetch-and-carry domain in the style of the paper's household domain:
; object fluents for attributes, a type with two parents, and a robot as a base.
(define (domain mini-household)
  (:requirements :strips :typing :object-fluents :negative-preconditions :equality)
  (:types
    room content color - object
    base - object
    furniture robot - base
    human - object
    transportable - object
    vessel - object
    cup bottle - vessel
    cup bottle - transportable
    flower - transportable)
  (:constants empty - content nowhere - base)
  (:predicates (arm-empty ?r - robot)
               (connected ?a - room ?b - room))
  (:functions (position ?t - transportable) - base
              (contains ?v - vessel) - content
              (colored ?t - transportable) - color
              (in ?b - base) - room
              (at ?r - robot) - base)
  (:action grasp
    :parameters (?r - robot ?t - transportable ?b - furniture)
    :precondition (and (arm-empty ?r) (= (at ?r) ?b) (= (position ?t) ?b))
    :effect (and (not (arm-empty ?r)) (assign (position ?t) ?r)))
  (:action drop
    :parameters (?r - robot ?t - transportable ?b - furniture)
    :precondition (and (= (at ?r) ?b) (= (position ?t) ?r))
    :effect (and (arm-empty ?r) (assign (position ?t) ?b)))
  (:action approach
    :parameters (?r - robot ?b - furniture ?room - room)
    :precondition (and (= (in ?r) ?room) (= (in ?b) ?room))
    :effect (assign (at ?r) ?b))
  (:action move
    :parameters (?r - robot ?from - room ?to - room)
    :precondition (and (= (in ?r) ?from) (connected ?from ?to))
    :effect (assign (in ?r) ?to)))
