(define (problem s1-move-to-garden)
  (:domain household)
  (:objects
    kitchen pantry living-room bathroom garden - room
    left right - side
    shelf-left shelf-right bathroom-shelf - shelf
    dining-table couch-table - table
    flowerbed - flowerbed
    omnirob - robot
    me friend - human
    water beer red-wine white-wine apple-juice orange-juice milk - drink
    balloon flute tumbler beer-mug - shape
    red green blue yellow white - color
    cup1 cup2 cup3 - cup
    glass1 glass2 glass3 glass4 glass5 glass6 - glass
    bottle1 bottle2 bottle3 - bottle
    vase1 vase2 vase3 - vase
    rose1 rose2 rose3 - rose
    tulip1 tulip2 - tulip
    sunflower1 - sunflower)
  (:init
    (connected kitchen pantry)
    (connected pantry kitchen)
    (connected kitchen living-room)
    (connected living-room kitchen)
    (connected living-room garden)
    (connected garden living-room)
    (connected living-room bathroom)
    (connected bathroom living-room)
    (arm-empty omnirob)
    (= (in shelf-left) pantry)
    (= (aligned shelf-left) left)
    (= (in shelf-right) pantry)
    (= (aligned shelf-right) right)
    (= (in bathroom-shelf) bathroom)
    (= (in dining-table) kitchen)
    (= (in couch-table) living-room)
    (= (in flowerbed) garden)
    (= (in me) living-room)
    (= (in friend) garden)
    (= (in omnirob) kitchen)
    (= (at omnirob) nowhere)
    (= (position cup1) dining-table)
    (= (colored cup1) red)
    (= (contains cup1) water)
    (= (position cup2) shelf-left)
    (= (colored cup2) blue)
    (= (contains cup2) empty)
    (= (position cup3) couch-table)
    (= (colored cup3) green)
    (= (contains cup3) beer)
    (= (position glass1) dining-table)
    (= (shaped glass1) balloon)
    (= (contains glass1) empty)
    (= (position glass2) couch-table)
    (= (shaped glass2) tumbler)
    (= (contains glass2) red-wine)
    (= (position glass3) shelf-right)
    (= (shaped glass3) beer-mug)
    (= (contains glass3) beer)
    (= (position glass4) dining-table)
    (= (shaped glass4) beer-mug)
    (= (contains glass4) empty)
    (= (position glass5) bathroom-shelf)
    (= (shaped glass5) flute)
    (= (contains glass5) white-wine)
    (= (position glass6) couch-table)
    (= (shaped glass6) tumbler)
    (= (contains glass6) water)
    (= (position bottle1) dining-table)
    (= (contains bottle1) beer)
    (= (position bottle2) shelf-left)
    (= (contains bottle2) red-wine)
    (= (position bottle3) shelf-right)
    (= (contains bottle3) orange-juice)
    (= (position vase1) shelf-right)
    (= (colored vase1) green)
    (= (position vase2) couch-table)
    (= (colored vase2) red)
    (= (position vase3) bathroom-shelf)
    (= (colored vase3) red)
    (= (position rose1) vase1)
    (= (colored rose1) red)
    (= (position rose2) dining-table)
    (= (colored rose2) red)
    (= (position rose3) flowerbed)
    (= (colored rose3) yellow)
    (= (position tulip1) vase3)
    (= (colored tulip1) yellow)
    (= (position tulip2) flowerbed)
    (= (colored tulip2) red)
    (= (position sunflower1) flowerbed)
    (= (colored sunflower1) yellow)))
