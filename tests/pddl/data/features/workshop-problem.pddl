; A frame of two legs and a top, with a clamp as a helper that comes out after the top;
; the frame needs the drill. A seat of one part stands apart; the stool needs the seat
; and the frame.
(define (problem workshop-stool)
  (:domain workshop)
  (:objects stool frame seat leg1 leg2 top clamp cushion - piece drill saw - tool)
  (:init (free drill) (free saw) (free leg1) (free leg2) (free top) (free clamp)
         (free cushion)
         (part leg1 frame) (part leg2 frame) (part top frame) (helper clamp frame)
         (needs frame drill)
         (before clamp top frame) (after top clamp frame)
         (part cushion seat)
         (part seat stool) (part frame stool) (needs stool saw))
  (:goal (done stool)))
