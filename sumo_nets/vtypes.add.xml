<?xml version="1.0" encoding="UTF-8"?>
<!-- SUMO drivers for every lanegame network (DESIGN section 8): the vehicle type is the
     ground truth for judging the controller's classifier, so the ids say what they are.

     All are 5 m x 2 m passenger cars (the controller's model), Krauss car following and the
     SL2015 sublane lane-change model (used with lateral-resolution > 0), centred in their lane
     between manoeuvres (latAlignment="center").

     aggressive: short headway (tau), large sigma (imperfect, jerky driving), fast (speedFactor),
                 small minGap, accepts small gaps (lcAssertive), never cooperates
                 (lcCooperative 0), changes lanes for speed eagerly and impatiently, and fast.
     cautious:   the opposite on every one of these.
     Neither pushes laterally (lcPushy 0); aggressive keeps SUMO's default lateral gap
     (minGapLat 0.6 m), cautious more (0.9 m). With lcPushy 0.8 and minGapLat 0.3, aggressive
     drivers squeezed past each other within one 4 m lane and touched (about 10 side
     collisions per 10 minutes at 1800 veh/h/lane); now SUMO drivers alone collided once in
     4 hours at capacity over 12 seeded runs, so collisions in an experiment are the controller's.
     normal:     SUMO's own passenger-car defaults, for experiments that want a middle ground;
                 it is not part of `mixed`, so that the ground truth of `mixed` is binary.
     mixed:      half aggressive, half cautious; what the bundled flows insert. -->
<additional>
    <vType id="aggressive" vClass="passenger" length="5" width="2" color="red"
           carFollowModel="Krauss" accel="3.0" decel="5.5" emergencyDecel="9" sigma="0.8" tau="0.6"
           minGap="1.5" speedFactor="1.15" speedDev="0.05"
           laneChangeModel="SL2015" lcAssertive="3.0" lcCooperative="0" lcSpeedGain="3.0"
           lcKeepRight="0.2" lcPushy="0" lcImpatience="0.5" lcSublane="1.0"
           latAlignment="center" maxSpeedLat="1.5" minGapLat="0.6"/>
    <vType id="normal" vClass="passenger" length="5" width="2" color="yellow"
           carFollowModel="Krauss" accel="2.6" decel="4.5" emergencyDecel="9" sigma="0.5" tau="1.0"
           minGap="2.5" speedFactor="1.0" speedDev="0.1"
           laneChangeModel="SL2015" lcAssertive="1.0" lcCooperative="1.0" lcSpeedGain="1.0"
           lcKeepRight="1.0" lcPushy="0" lcImpatience="0" lcSublane="1.0"
           latAlignment="center" maxSpeedLat="1.0" minGapLat="0.6"/>
    <vType id="cautious" vClass="passenger" length="5" width="2" color="blue"
           carFollowModel="Krauss" accel="2.0" decel="3.5" emergencyDecel="9" sigma="0.1" tau="1.8"
           minGap="3.5" speedFactor="0.9" speedDev="0.05"
           laneChangeModel="SL2015" lcAssertive="0.5" lcCooperative="1.0" lcSpeedGain="0.5"
           lcKeepRight="1.5" lcPushy="0" lcImpatience="0" lcSublane="0.5"
           latAlignment="center" maxSpeedLat="0.8" minGapLat="0.9"/>
    <vTypeDistribution id="mixed" vTypes="aggressive cautious" probabilities="0.5 0.5"/>
</additional>
