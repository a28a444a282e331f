; The paper's fetch-and-carry experiment in the household domain: a cup on one of the
; two pantry shelves, to be put on the dining table in the kitchen.
(define (problem fetch-cup-right)
  (:domain household)
  (:objects
    kitchen pantry - room
    left right - side
    shelf-left shelf-right - shelf
    dining-table - table
    omnirob - robot
    me - human
    water - drink
    red - color
    cup1 - cup)
  (:init
    (connected kitchen pantry)
    (connected pantry kitchen)
    (arm-empty omnirob)
    (= (in shelf-left) pantry)
    (= (aligned shelf-left) left)
    (= (in shelf-right) pantry)
    (= (aligned shelf-right) right)
    (= (in dining-table) kitchen)
    (= (in me) kitchen)
    (= (in omnirob) pantry)
    (= (at omnirob) nowhere)
    (= (position cup1) shelf-right)
    (= (colored cup1) red)
    (= (contains cup1) water))
  (:goal (= (position cup1) dining-table)))
