(define (problem mini-1)
  (:domain mini-household)
  (:objects kitchen pantry - room
            water juice - content
            red blue - color
            table shelf - furniture
            robby - robot
            cup1 cup2 cup3 - cup
            bottle1 - bottle
            rose - flower)
  (:init (arm-empty robby)
         (connected kitchen pantry) (connected pantry kitchen)
         (= (in table) kitchen) (= (in shelf) pantry) (= (in robby) kitchen)
         (= (at robby) table)
         (= (position cup1) table) (= (position cup2) table) (= (position cup3) shelf)
         (= (position bottle1) shelf) (= (position rose) table)
         (= (contains cup1) water) (= (contains cup2) juice) (= (contains cup3) water)
         (= (contains bottle1) juice)
         (= (colored cup1) red) (= (colored cup2) blue) (= (colored cup3) red)
         (= (colored rose) red)))
