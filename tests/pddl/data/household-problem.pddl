; Give the red wine glass to my friend (scenario S5 of the paper, in small).
(define (problem red-wine-for-friend)
  (:domain household)
  (:objects kitchen pantry living-room garden - room
            shelf-left - shelf couch-table - table
            me friend - human omnirob - robot
            glass1 - glass bottle1 - bottle vase1 - vase rose1 - rose
            red-wine - drink red - color balloon - shape)
  (:init (arm-empty omnirob) (= (in omnirob) kitchen) (= (at omnirob) nowhere)
         (connected kitchen pantry) (connected pantry kitchen)
         (connected kitchen living-room) (connected living-room kitchen)
         (connected living-room garden) (connected garden living-room)
         (= (in shelf-left) pantry) (= (in couch-table) living-room)
         (= (in me) living-room) (= (in friend) garden)
         (= (position glass1) couch-table) (= (contains glass1) empty)
         (= (shaped glass1) balloon)
         (= (position bottle1) shelf-left) (= (contains bottle1) red-wine)
         (= (position vase1) shelf-left) (= (colored vase1) red)
         (= (position rose1) vase1) (= (colored rose1) red))
  (:goal (exists (?g - glass) (and (= (contains ?g) red-wine) (= (position ?g) friend)))))
