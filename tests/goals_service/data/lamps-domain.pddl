; Two charged batteries, three lamps: any two lamps can be lit, never all three. A photo
; of three different lamps lit is relaxed-reachable (each lamp can be lit), and the pair
; reachability of h^2 sees nothing wrong with any two of them; only a search that runs
; out of batteries proves it impossible.
(define (domain lamps)
  (:requirements :strips :typing)
  (:types lamp battery)
  (:predicates
    (charged ?b - battery)
    (lit ?l - lamp)
    (photographed ?x - lamp ?y - lamp ?z - lamp))
  (:action power
    :parameters (?l - lamp ?b - battery)
    :precondition (charged ?b)
    :effect (and (lit ?l) (not (charged ?b))))
  (:action photograph
    :parameters (?x - lamp ?y - lamp ?z - lamp)
    :precondition (and (lit ?x) (lit ?y) (lit ?z))
    :effect (photographed ?x ?y ?z)))
