; Baustelle construction domain (DESIGN.md section 2).
;
; A tower crane brings each part from the stock yard into the air, hands it to a mobile
; manipulator, and the mobile robot sets it down at its target pose. Every part goes through the
; same four actions, so placing n parts takes at least 4 n actions:
;
;   instock --pick--> held by the crane --liftUp--> lifted --handover--> held by the mobile
;           --place--> placed
;
; Static facts (never changed by an action) come from the design: (ground ?p) for parts that
; touch the ground, (neighbor ?p ?q) for both directions of every neighbour pair. The planner
; grounds the quantified support condition of place into a disjunction over the actual
; neighbours of each part.

(define (domain construction)
  (:requirements :strips :typing :negative-preconditions :disjunctive-preconditions
                 :existential-preconditions)

  (:types crane mobile - robot
          part)

  (:predicates
    (instock ?p - part)             ; lying in the stock yard
    (free ?r - robot)               ; the hook or gripper is empty: a robot holds at most one part
    (holds ?r - robot ?p - part)    ; ?r carries ?p
    (lifted ?p - part)              ; ?p hangs clear of the stock (set by liftUp, cleared by place)
    (placed ?p - part)              ; ?p is at its target pose and stays there
    (ground ?p - part)              ; static: ?p stands on the ground in the design
    (neighbor ?p ?q - part))        ; static: ?p and ?q are neighbours in the design

  ; The crane grasps a stocked part with its hook: [touch hook p] (stable hook p).
  (:action pick
    :parameters (?c - crane ?p - part)
    :precondition (and (instock ?p) (free ?c))
    :effect (and (not (instock ?p)) (not (free ?c)) (holds ?c ?p)))

  ; The crane lifts the part clear of the stock: (postLift p stock).
  (:action liftUp
    :parameters (?c - crane ?p - part)
    :precondition (and (holds ?c ?p) (not (lifted ?p)))
    :effect (lifted ?p))

  ; The mobile robot takes the lifted part from the crane, which is free again:
  ; [touch gripper p] (stable gripper p) (preHandover p target(p)).
  (:action handover
    :parameters (?m - mobile ?p - part ?c - crane)
    :precondition (and (holds ?c ?p) (lifted ?p) (free ?m))
    :effect (and (not (holds ?c ?p)) (free ?c) (holds ?m ?p) (not (free ?m))))

  ; The mobile robot sets the part down at its target: [stable target p] (fitPose p target(p)).
  ; Support rule ("one connection"): a ground part, or a part with at least one placed neighbour.
  (:action place
    :parameters (?m - mobile ?p - part)
    :precondition (and (holds ?m ?p)
                       (or (ground ?p)
                           (exists (?q - part) (and (neighbor ?p ?q) (placed ?q)))))
    :effect (and (placed ?p) (not (holds ?m ?p)) (free ?m) (not (lifted ?p))))
)
