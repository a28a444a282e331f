; The household of the referring-expression goal-formulation paper: five rooms, one mobile
; manipulator, two humans, vessels with drinks, vases and flowers.
;
; State is kept in object-valued functions (:object-fluents), as in the paper's own system:
;   (position ?t)  where a transportable is: a furniture, a human holding it, the robot
;                  carrying it (its gripper), or a vase a flower stands in
;   (at ?r)        the base the robot stands at; the constant `nowhere` right after moving
;                  (nothing is ever handled at `nowhere`: a thing whose position is
;                  `nowhere` is lost to the robot, e.g. one the camera no longer sees)
;   (in ?b)        the room of a furniture, a human or the robot (a vase has none: it is
;                  wherever its position is)
;   (contains ?v)  a drink, or the constant `empty`
;
; Rules that keep the delete relaxation honest (every relaxed-reachable goal is plannable):
; moving, approaching, grasping, dropping, giving, arranging and picking can all be undone,
; and pouring does not use up its source (a bottle or a glass serves more than one pour).
; The only consumption is `drink`, which empties the vessel drunk from.
;
; Parameters named in an action's effects come first. The trailing ones (?from of move,
; ?room of approach, ?b of grasp, arrange, pick and pour, ?v of pick) only say where the
; action happens, so a goal made from the action's effects leaves them open. `pour` keeps
; the paper's order from, to, liquid, although ?from is not named in its effect either.

(define (domain household)
  (:requirements :strips :typing :negative-preconditions :equality :object-fluents)

  (:types
    base transportable room side color shape content - object
    furniture robot human - base
    shelf table flowerbed - furniture
    vessel vase flower - transportable
    ; a vase is carried like any transportable and holds flowers like any base
    vase - base
    bottle cup glass - vessel
    tulip sunflower rose - flower
    drink - content)

  (:constants
    empty - content
    nowhere - base)

  (:predicates
    (arm-empty ?r - robot)
    (connected ?from ?to - room)
    ; ?h drank ?c from ?v: the lasting effect of `drink`, so the goal names all three
    (drank ?h - human ?c - drink ?v - vessel))

  (:functions
    (position ?t - transportable) - base
    (at ?r - robot) - base
    (in ?b - base) - room
    (contains ?v - vessel) - content
    (colored ?t - transportable) - color
    (shaped ?g - glass) - shape
    (aligned ?s - shelf) - side)

  ; Drive to a neighbouring room; the robot no longer stands at any base.
  (:action move
    :parameters (?r - robot ?to - room ?from - room)
    :precondition (and (= (in ?r) ?from)
                       (connected ?from ?to))
    :effect (and (assign (in ?r) ?to)
                 (assign (at ?r) nowhere)))

  ; Go up to a furniture or a human in the robot's room.
  (:action approach
    :parameters (?r - robot ?b - base ?room - room)
    :precondition (and (= (in ?r) ?room)
                       (= (in ?b) ?room)
                       (not (= ?b ?r)))
    :effect (assign (at ?r) ?b))

  ; Take a transportable from the base the robot stands at (a furniture or a human).
  (:action grasp
    :parameters (?r - robot ?t - transportable ?b - base)
    :precondition (and (arm-empty ?r)
                       (not (= ?b nowhere))
                       (= (at ?r) ?b)
                       (= (position ?t) ?b))
    :effect (and (not (arm-empty ?r))
                 (assign (position ?t) ?r)))

  ; Put the carried transportable on the furniture the robot stands at.
  (:action drop
    :parameters (?r - robot ?t - transportable ?f - furniture)
    :precondition (and (= (at ?r) ?f)
                       (= (position ?t) ?r))
    :effect (and (arm-empty ?r)
                 (assign (position ?t) ?f)))

  ; Hand the carried transportable to the human the robot stands at.
  (:action give
    :parameters (?r - robot ?t - transportable ?h - human)
    :precondition (and (= (at ?r) ?h)
                       (= (position ?t) ?r))
    :effect (and (arm-empty ?r)
                 (assign (position ?t) ?h)))

  ; Put the carried flower into a vase standing at the robot's base.
  (:action arrange
    :parameters (?r - robot ?f - flower ?v - vase ?b - base)
    :precondition (and (= (position ?f) ?r)
                       (not (= ?b nowhere))
                       (= (at ?r) ?b)
                       (= (position ?v) ?b))
    :effect (and (arm-empty ?r)
                 (assign (position ?f) ?v)))

  ; Take a flower out of a vase standing at the robot's base.
  (:action pick
    :parameters (?r - robot ?f - flower ?v - vase ?b - base)
    :precondition (and (arm-empty ?r)
                       (= (position ?f) ?v)
                       (not (= ?b nowhere))
                       (= (at ?r) ?b)
                       (= (position ?v) ?b))
    :effect (and (not (arm-empty ?r))
                 (assign (position ?f) ?r)))

  ; Pour ?l from the carried vessel into an empty one standing at the robot's base.
  ; The source keeps its content: one bottle fills many glasses.
  (:action pour
    :parameters (?r - robot ?from - vessel ?to - vessel ?l - drink ?b - base)
    :precondition (and (= (position ?from) ?r)
                       (= (contains ?from) ?l)
                       (not (= ?b nowhere))
                       (= (at ?r) ?b)
                       (= (position ?to) ?b)
                       (= (contains ?to) empty))
    :effect (assign (contains ?to) ?l))

  ; Help the human the robot stands at to drink ?c from the carried vessel, emptying it.
  (:action drink
    :parameters (?r - robot ?h - human ?c - drink ?v - vessel)
    :precondition (and (= (at ?r) ?h)
                       (= (position ?v) ?r)
                       (= (contains ?v) ?c))
    :effect (and (assign (contains ?v) empty)
                 (drank ?h ?c ?v))))
