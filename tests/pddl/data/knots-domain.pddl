; Shapes of relaxed rules that the other domains lack, for the reachability property
; tests: repeated variables in a body atom and in an effect, a cyclic precondition
; network, a join of a dynamic predicate with itself, inequalities between variables, a
; static negative atom over two variables, an existential variable that is no parameter,
; a variable in no atom, a constant in an atom, and a nullary predicate.
(define (domain knots)
  (:requirements :typing :negative-preconditions :equality :existential-preconditions)
  (:types node colour - object)
  (:constants hub - node)
  (:predicates (ready) (edge ?x ?y - node) (mark ?x - node) (paint ?x - node ?c - colour)
               (pair ?x ?y - node) (blocked ?x ?y - node) (seen ?x ?y - node))
  (:action start
    :parameters ()
    :precondition (and (ready) (not (blocked hub hub)))
    :effect (mark hub))
  (:action close
    :parameters (?x - node)
    :precondition (mark ?x)
    :effect (edge ?x ?x))
  (:action mirror
    :parameters (?x - node)
    :precondition (edge ?x ?x)
    :effect (pair ?x ?x))
  (:action triangle
    :parameters (?x ?y ?z - node)
    :precondition (and (edge ?x ?y) (edge ?y ?z) (edge ?z ?x) (not (= ?x ?y)))
    :effect (mark ?z))
  (:action hop
    :parameters (?x ?y ?z - node)
    :precondition (and (edge ?x ?y) (edge ?y ?z))
    :effect (seen ?x ?z))
  (:action step
    :parameters (?x ?y - node)
    :precondition (and (mark ?x) (edge ?x ?y) (not (blocked ?x ?y)) (not (= ?x ?y)))
    :effect (and (mark ?y) (seen ?x ?y)))
  (:action spread
    :parameters (?x - node ?c - colour)
    :precondition (exists (?y - node) (and (paint ?y ?c) (edge ?y ?x)))
    :effect (paint ?x ?c))
  (:action pair-up
    :parameters (?x ?y - node)
    :precondition (and (mark ?x) (not (= ?x ?y)))
    :effect (pair ?x ?y))
  (:action from-hub
    :parameters (?y - node)
    :precondition (edge hub ?y)
    :effect (edge ?y hub)))
