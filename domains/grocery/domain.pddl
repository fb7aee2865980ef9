; Grocery packing (LESAMPLE, Adu-Bredu et al., RA-L 2021, Section VI-C), with the paper's
; printed schemas corrected: picking an object frees what it rested on, heavy items go only
; on the box floor (a finite number of slots), light items only on top of packed items, and
; any item may be put down on the table. Goal (in the problem): every object packed.
(define (domain grocery)
  (:requirements :strips :typing)
  (:types item slot)
  (:predicates
    (on-table ?x - item)
    (on ?x - item ?y - item)
    (at-slot ?x - item ?s - slot)
    (slot-free ?s - slot)
    (clear ?x - item)
    (holding ?x - item)
    (handempty)
    (packed ?x - item)
    (heavy ?x - item)
    (light ?x - item))

  (:action pick
    :parameters (?x - item)
    :precondition (and (on-table ?x) (clear ?x) (handempty))
    :effect (and (holding ?x) (not (on-table ?x)) (not (handempty))))

  (:action unstack
    :parameters (?x - item ?y - item)
    :precondition (and (on ?x ?y) (clear ?x) (handempty))
    :effect (and (holding ?x) (clear ?y) (not (on ?x ?y)) (not (packed ?x))
                 (not (handempty))))

  (:action unpack
    :parameters (?x - item ?s - slot)
    :precondition (and (at-slot ?x ?s) (clear ?x) (handempty))
    :effect (and (holding ?x) (slot-free ?s) (not (at-slot ?x ?s)) (not (packed ?x))
                 (not (handempty))))

  (:action put-down
    :parameters (?x - item)
    :precondition (holding ?x)
    :effect (and (on-table ?x) (handempty) (not (holding ?x))))

  (:action pack-heavy
    :parameters (?x - item ?s - slot)
    :precondition (and (holding ?x) (heavy ?x) (slot-free ?s))
    :effect (and (at-slot ?x ?s) (packed ?x) (handempty) (not (slot-free ?s))
                 (not (holding ?x))))

  (:action pack-light
    :parameters (?x - item ?y - item)
    :precondition (and (holding ?x) (light ?x) (packed ?y) (clear ?y))
    :effect (and (on ?x ?y) (packed ?x) (handempty) (not (clear ?y)) (not (holding ?x)))))
