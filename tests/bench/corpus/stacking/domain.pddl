; A look-alike of the blocks world, written for refplan's corpus test: a gripper stacks
; tiles. Relaxed reachability alone offers (put-on t1 t1) and (lift-off t1 t1).
(define (domain stacking)
  (:requirements :strips :typing)
  (:types tile)
  (:predicates (on ?x ?y - tile) (on-floor ?x - tile) (free ?x - tile)
               (gripping ?x - tile) (gripper-free))
  (:action lift
    :parameters (?x - tile)
    :precondition (and (free ?x) (on-floor ?x) (gripper-free))
    :effect (and (gripping ?x) (not (free ?x)) (not (on-floor ?x)) (not (gripper-free))))
  (:action lower
    :parameters (?x - tile)
    :precondition (gripping ?x)
    :effect (and (on-floor ?x) (free ?x) (gripper-free) (not (gripping ?x))))
  (:action put-on
    :parameters (?x - tile ?y - tile)
    :precondition (and (gripping ?x) (free ?y))
    :effect (and (on ?x ?y) (free ?x) (gripper-free) (not (gripping ?x)) (not (free ?y))))
  (:action lift-off
    :parameters (?x - tile ?y - tile)
    :precondition (and (on ?x ?y) (free ?x) (gripper-free))
    :effect (and (gripping ?x) (free ?y) (not (on ?x ?y)) (not (free ?x))
                 (not (gripper-free)))))
