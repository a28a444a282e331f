; A household after the paper's timing experiment: rooms, a mobile manipulator, humans,
; vessels with drinks, vases that hold flowers. A vase is both carried (transportable) and
; a place things stand on (base): two parent types, declared in two groups.
(define (domain household)
  (:requirements :strips :typing :negative-preconditions :equality :object-fluents)
  (:types
    furniture robot human - base
    vessel vase flower - transportable
    vase - base
    base transportable room color shape content - object
    shelf table flowerbed - furniture
    bottle cup glass - vessel
    tulip sunflower rose - flower
    drink - content)
  (:constants empty - content
              nowhere - base)
  (:predicates (arm-empty ?r - robot)
               (connected ?from ?to - room)
               (drank ?h - human ?c - drink ?v - vessel))
  (:functions (position ?t - transportable) - base
              (at ?r - robot) - base
              (in ?b - base) - room
              (contains ?v - vessel) - content
              (colored ?t - transportable) - color
              (shaped ?g - glass) - shape)
  (:action move
    :parameters (?r - robot ?to - room ?from - room)
    :precondition (and (= (in ?r) ?from) (connected ?from ?to))
    :effect (and (assign (in ?r) ?to) (assign (at ?r) nowhere)))
  (:action approach
    :parameters (?r - robot ?b - base ?room - room)
    :precondition (and (= (in ?r) ?room) (= (in ?b) ?room) (not (= ?b ?r)))
    :effect (assign (at ?r) ?b))
  (:action grasp
    :parameters (?r - robot ?t - transportable ?b - base)
    :precondition (and (arm-empty ?r) (= (at ?r) ?b) (= (position ?t) ?b))
    :effect (and (not (arm-empty ?r)) (assign (position ?t) ?r)))
  (:action drop
    :parameters (?r - robot ?t - transportable ?f - furniture)
    :precondition (and (= (at ?r) ?f) (= (position ?t) ?r))
    :effect (and (arm-empty ?r) (assign (position ?t) ?f)))
  (:action give
    :parameters (?r - robot ?t - transportable ?h - human)
    :precondition (and (= (at ?r) ?h) (= (position ?t) ?r))
    :effect (and (arm-empty ?r) (assign (position ?t) ?h)))
  (:action arrange
    :parameters (?r - robot ?f - flower ?v - vase ?b - base)
    :precondition (and (= (position ?f) ?r) (= (at ?r) ?b) (= (position ?v) ?b))
    :effect (and (arm-empty ?r) (assign (position ?f) ?v)))
  (:action pick
    :parameters (?r - robot ?f - flower ?v - vase ?b - base)
    :precondition (and (arm-empty ?r) (= (position ?f) ?v) (= (at ?r) ?b) (= (position ?v) ?b))
    :effect (and (not (arm-empty ?r)) (assign (position ?f) ?r)))
  (:action pour
    :parameters (?r - robot ?from - vessel ?to - vessel ?l - drink ?b - base)
    :precondition (and (= (position ?from) ?r) (= (contains ?from) ?l) (= (at ?r) ?b)
                       (= (position ?to) ?b) (= (contains ?to) empty))
    :effect (assign (contains ?to) ?l))
  (:action drink
    :parameters (?r - robot ?h - human ?c - drink ?v - vessel)
    :precondition (and (= (at ?r) ?h) (= (position ?v) ?r) (= (contains ?v) ?c))
    :effect (and (assign (contains ?v) empty) (drank ?h ?c ?v))))
