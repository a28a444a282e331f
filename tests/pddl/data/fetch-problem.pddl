(define (problem cup-on-table)
  (:domain fetch)
  (:objects cup01 cup02 - cup
            bottle01 - bottle
            shelf01 shelf02 - shelf
            table01 - table
            omnirob - robot
            water - content)
  (:init (arm-empty omnirob)
         (= (at omnirob) shelf02)
         (= (position cup01) shelf02)
         (= (position cup02) shelf01)
         (= (position bottle01) shelf01)
         (= (contains cup01) water)
         (= (contains cup02) empty))
  (:goal (exists (?c - cup) (and (= (contains ?c) water) (= (position ?c) table01)))))
