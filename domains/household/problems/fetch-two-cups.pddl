; Two cups to fetch in the household domain (domains/household/experiments/fetch-two-cups.toml):
; the red one on the left pantry shelf, the blue one on the right, both for the dining table.
(define (problem fetch-two-cups)
  (:domain household)
  (:objects
    kitchen pantry - room
    left right - side
    shelf-left shelf-right - shelf
    dining-table - table
    omnirob - robot
    me - human
    water - drink
    red blue - color
    cup1 cup2 - cup)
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
    (= (position cup1) shelf-left)
    (= (colored cup1) red)
    (= (contains cup1) water)
    (= (position cup2) shelf-right)
    (= (colored cup2) blue)
    (= (contains cup2) water))
  (:goal (and (= (position cup1) dining-table) (= (position cup2) dining-table))))
