; Sussman's anomaly: C on A, B on the table; goal A on B on C. Optimal length 6.
(define (problem sussman)
  (:domain blocksworld)
  (:objects a b c)
  (:init (on c a) (on-table a) (on-table b) (clear c) (clear b) (arm-empty))
  (:goal (and (on a b) (on b c))))
