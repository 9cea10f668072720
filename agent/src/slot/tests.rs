use super::*;
use crate::actions::A0;

fn frame(tick: u64, acts: &[f32]) -> FeatureFrame {
    FeatureFrame { tick, run_id: 7, slot: 2, ..crate::test_frames::from_activations(acts) }
}

fn cfg(timeout: u64) -> AgentConfig {
    let mut c = AgentConfig::default();
    c.nav.timeout = timeout;
    c
}

#[test]
fn episodes_time_out_reset_to_start_and_the_trial_ends_halted() {
    let sim = SimConfig::default();
    let mut a = SlotAgent::new(AgentKind::Nav(NavAgent::Primitive), &cfg(5), &sim, 1, 0, 2);
    let pose = PoseFrame { x: 1.5, y: 2.5, theta: 0.25, ..Default::default() };
    let mut cmd = MotorCommand::default();
    let mut records = vec![];
    let mut t = 0;
    while !a.done() {
        let f = frame(t, &[0.9, 0.1]);
        if let Some(r) = a.act(&f, &pose, &mut cmd) {
            records.push((r, cmd));
        } else {
            assert_eq!(cmd.reset, ResetKind::None as u8);
            assert!(cmd.v != 0.0 || cmd.omega != 0.0, "a primitive always moves");
            assert_eq!(cmd.new_decision, 1, "every primitive step is a decision");
            assert!(cmd.action < 4);
        }
        assert_eq!((cmd.run_id, cmd.tick, cmd.slot), (7, t, 2));
        t += 1;
        assert!(t < 100);
    }
    // Episode 0: frames 0..=5 (5 steps), reset at 5; episode 1: frames 6..=11.
    assert_eq!(records.len(), 2);
    let (r0, c0) = records[0];
    assert_eq!((r0.episode, r0.steps, r0.decisions, r0.end_tick, r0.outcome), (0, 5, 5, 5, Outcome::Timeout as u8));
    assert_eq!(r0.ret, -5.0);
    assert_eq!(r0.end_pose, [1.5, 2.5, 0.25]);
    assert_eq!((c0.reset, c0.episode), (ResetKind::Start as u8, 1));
    let (r1, c1) = records[1];
    assert_eq!((r1.episode, r1.end_tick), (1, 11));
    assert_eq!((c1.reset, c1.v, c1.omega, c1.episode), (ResetKind::Halt as u8, 0.0, 0.0, 1), "done: halt");
    a.act(&frame(12, &[0.9, 0.1]), &pose, &mut cmd);
    assert_eq!((cmd.v, cmd.omega, cmd.reset, cmd.new_decision), (0.0, 0.0, ResetKind::Halt as u8, 0));
}

#[test]
fn the_goal_is_terminal_and_stalls_cost_six() {
    let sim = SimConfig::default();
    let mut a = SlotAgent::new(AgentKind::Nav(NavAgent::Primitive), &cfg(100), &sim, 1, 0, 1);
    let pose = PoseFrame::default();
    let mut cmd = MotorCommand::default();
    assert!(a.act(&frame(0, &[0.9, 0.1]), &pose, &mut cmd).is_none());
    assert!(a.act(&frame(1, &[0.9, 0.1]), &pose, &mut cmd).is_none());
    let stalled = FeatureFrame { stall: 1, ..frame(2, &[0.9, 0.1]) };
    assert!(a.act(&stalled, &pose, &mut cmd).is_none());
    let goal = FeatureFrame { in_goal: 1, ..frame(3, &[0.9, 0.1]) };
    let r = a.act(&goal, &pose, &mut cmd).expect("the goal ends the episode");
    assert_eq!((r.steps, r.outcome, r.ret), (3, Outcome::Goal as u8, -1.0 - 6.0 + 0.0));
    assert!(a.done());
    // The last update was terminal: Q of the pair taken at frame 2 moved by α(0 − 0)·1 = 0,
    // and the stalled state's key carries stall = 1.
    let l = a.nav_learner().unwrap();
    assert_eq!(l.steps(), 3);
    assert!(l.q_values(&NavKey::of(&stalled, false)).is_some());
}

#[test]
fn options_run_tf_then_the_winners_hc_as_one_decision() {
    let sim = SimConfig::default();
    let mut c = cfg(1000);
    c.hc.c_w = 3;
    let mut a = SlotAgent::new(AgentKind::Nav(NavAgent::Options), &c, &sim, 5, 0, 1);
    let pose = PoseFrame::default();
    let mut cmd = MotorCommand::default();
    a.act(&frame(0, &[0.2, 0.9, 0.1]), &pose, &mut cmd);
    assert_eq!(cmd.new_decision, 1);
    let first = cmd.action;
    assert_eq!(first / 4, 1, "an option of prototype 1");
    // TF_i1 runs while 1 wins ...
    a.act(&frame(1, &[0.2, 0.8, 0.1]), &pose, &mut cmd);
    assert_eq!((cmd.new_decision, cmd.action), (0, first));
    // ... ends when 2 wins; HC_2 starts within the same decision and runs c_w = 3 steps
    // on a flat feature before Eq. 4 ends it.
    for t in 2..5 {
        a.act(&frame(t, &[0.2, 0.3, 0.6]), &pose, &mut cmd);
        assert_eq!(cmd.new_decision, 0, "tick {t}");
    }
    a.act(&frame(5, &[0.2, 0.3, 0.6]), &pose, &mut cmd);
    assert_eq!(cmd.new_decision, 1, "HC_2 terminated: a new decision");
    assert_eq!(cmd.action / 4, 2);
    let l = a.nav_learner().unwrap();
    assert_eq!(l.steps(), 5, "one SMDP update of k = 5");
}

#[test]
fn macros_run_the_open_loop_tf_then_the_probing_hc() {
    let sim = SimConfig::default();
    let mut a = SlotAgent::new(AgentKind::Nav(NavAgent::Macros), &cfg(1000), &sim, 8, 0, 1);
    let pose = PoseFrame::default();
    let mut cmd = MotorCommand::default();
    let basis = MotorBasis::from_sim(&sim);
    a.act(&frame(0, &[0.2, 0.9]), &pose, &mut cmd);
    let i = (cmd.action % 4) as usize;
    assert_eq!((cmd.new_decision, cmd.action / 4), (1, 1));
    assert_eq!((cmd.v, cmd.omega), basis.command(A0[i]), "the macro repeats a pure A⁰ action");
    a.act(&frame(1, &[0.3, 0.8]), &pose, &mut cmd);
    assert_eq!((cmd.v, cmd.omega, cmd.new_decision), (basis.command(A0[i]).0, basis.command(A0[i]).1, 0));
    // Prototype 0 wins: the HC macro of 0 starts probing with A⁰[0], then its inverse.
    a.act(&frame(2, &[0.8, 0.3]), &pose, &mut cmd);
    assert_eq!(((cmd.v, cmd.omega), cmd.new_decision), (basis.command(A0[0]), 0));
    a.act(&frame(3, &[0.8, 0.3]), &pose, &mut cmd);
    assert_eq!((cmd.v, cmd.omega), basis.command(A0[1]));
    // Flat everywhere: after the 8 probe steps the macro stops and a new decision starts.
    for t in 4..10 {
        a.act(&frame(t, &[0.8, 0.3]), &pose, &mut cmd);
        assert_eq!(cmd.new_decision, 0, "tick {t}");
    }
    a.act(&frame(10, &[0.8, 0.3]), &pose, &mut cmd);
    assert_eq!((cmd.new_decision, cmd.action / 4), (1, 0));
    assert_eq!(a.nav_learner().unwrap().steps(), 10);
}

#[test]
fn hc_experiment_seeks_its_feature_with_uncounted_resets() {
    let sim = SimConfig::default();
    let mut c = cfg(1000);
    c.hc.c_w = 2;
    let kind = AgentKind::Hc(HcExperiment { feature: 1, learned: true, top_n: 4 });
    let mut a = SlotAgent::new(kind, &c, &sim, 3, 0, 2);
    let pose = PoseFrame::default();
    let mut cmd = MotorCommand::default();
    a.act(&frame(0, &[0.9, 0.2]), &pose, &mut cmd);
    assert_eq!(cmd.reset, ResetKind::RandomFree as u8, "every episode starts at a random pose");
    a.act(&frame(1, &[0.9, 0.2]), &pose, &mut cmd);
    assert_eq!(cmd.reset, ResetKind::RandomFree as u8, "feature 1 does not win: try again");
    a.act(&frame(2, &[0.2, 0.5]), &pose, &mut cmd);
    assert_eq!((cmd.reset, cmd.new_decision), (ResetKind::None as u8, 1));
    assert!(a.act(&frame(3, &[0.2, 0.7]), &pose, &mut cmd).is_none());
    assert!(a.act(&frame(4, &[0.2, 0.701]), &pose, &mut cmd).is_none(), "window (0.2, 0.001): mean ≥ c_stop");
    let r = a.act(&frame(5, &[0.2, 0.702]), &pose, &mut cmd).expect("Eq. 4 ends it");
    assert_eq!((r.steps, r.decisions, r.outcome), (3, 1, Outcome::Goal as u8));
    assert_eq!(r.max_feature, 0.702);
    let d1 = 0.7f32 as f64 - 0.5f32 as f64;
    let d2 = 0.701f32 as f64 - 0.7f32 as f64;
    let want = (10.0 * d1 - 0.001) + (10.0 * d2 - 0.001) + 0.702f32 as f64;
    assert!((r.ret - want).abs() < 1e-9, "{} vs {want}", r.ret);
    assert_eq!((cmd.reset, cmd.episode), (ResetKind::RandomFree as u8, 1));
}

#[test]
fn tf_experiment_places_then_follows_until_the_winner_changes() {
    let sim = SimConfig::default();
    for learned in [false, true] {
        let kind = AgentKind::Tf(TfExperiment { place: [0.6, 5.0, 0.0], learned, progress: 0 });
        let mut a = SlotAgent::new(kind, &cfg(1000), &sim, 3, 0, 1);
        let pose = PoseFrame::default();
        let mut cmd = MotorCommand::default();
        a.act(&frame(0, &[0.1, 0.9]), &pose, &mut cmd);
        assert_eq!((cmd.reset, cmd.reset_pose), (ResetKind::Pose as u8, [0.6, 5.0, 0.0]));
        a.act(&frame(1, &[0.1, 0.9]), &pose, &mut cmd);
        assert_eq!(cmd.v, 0.25, "forward at u¹ (corrections only turn)");
        assert_eq!(cmd.new_decision, 1);
        if !learned {
            assert_eq!(cmd.omega, 0.0, "the macro never corrects");
        }
        assert!(a.act(&frame(2, &[0.2, 0.8]), &pose, &mut cmd).is_none());
        let r = a.act(&frame(3, &[0.8, 0.3]), &pose, &mut cmd).expect("prototype 1 lost");
        assert_eq!(r.steps, 2);
        assert!((r.ret - 0.8f32 as f64).abs() < 1e-12, "Eq. 2: f_j, then 0 at termination");
        assert!(a.done());
    }
}

#[test]
fn babbling_holds_actions_and_redraws_on_a_stall() {
    let sim = SimConfig::default();
    let mut c = cfg(10_000);
    c.babble = soda_shared::config::BabbleConfig { min_hold: 50, max_hold: 50, ..Default::default() };
    let mut a = SlotAgent::new(AgentKind::Babble(BabbleKind::Primitive), &c, &sim, 3, 0, 1);
    let pose = PoseFrame::default();
    let mut cmd = MotorCommand::default();
    a.act(&frame(0, &[]), &pose, &mut cmd);
    let held = cmd.action;
    for t in 1..50 {
        a.act(&frame(t, &[]), &pose, &mut cmd);
        assert_eq!((cmd.action, cmd.new_decision), (held, 0));
    }
    a.act(&frame(50, &[]), &pose, &mut cmd);
    assert_eq!(cmd.new_decision, 1, "the hold ran out");
    a.act(&FeatureFrame { stall: 1, ..frame(51, &[]) }, &pose, &mut cmd);
    assert_eq!(cmd.new_decision, 1, "a stall redraws at once");
}

#[test]
fn same_seed_same_commands() {
    let sim = SimConfig::default();
    let run = |seed| {
        let mut a = SlotAgent::new(AgentKind::Nav(NavAgent::Options), &cfg(50), &sim, seed, 4, 3);
        let mut out = vec![];
        let mut cmd = MotorCommand::default();
        for t in 0..200u64 {
            let x = (t % 17) as f32 / 17.0;
            a.act(&frame(t, &[x, 1.0 - x, 0.5]), &PoseFrame::default(), &mut cmd);
            out.push((cmd.v.to_bits(), cmd.omega.to_bits(), cmd.action, cmd.reset));
        }
        out
    };
    assert_eq!(run(9), run(9));
    assert_ne!(run(9), run(10));
}

#[test]
fn bad_kinds_are_refused_with_the_fix() {
    let sim = SimConfig::default();
    let e = SlotAgent::try_new(
        AgentKind::Tf(TfExperiment { place: [0.0; 3], learned: true, progress: 4 }),
        &cfg(9),
        &sim,
        0,
        0,
        1,
    )
    .err()
    .unwrap();
    assert!(e.to_string().contains("fix"), "{e}");
    let e =
        SlotAgent::try_new(AgentKind::Hc(HcExperiment { feature: 0, learned: true, top_n: 9 }), &cfg(9), &sim, 0, 0, 1)
            .err()
            .unwrap();
    assert!(matches!(e, AgentError::TopN(9)));
    let e = SlotAgent::try_new(AgentKind::Nav(NavAgent::Primitive), &cfg(0), &sim, 0, 0, 1).err().unwrap();
    assert!(e.to_string().contains("nav.timeout"), "{e}");
}

#[test]
fn a_scripted_agent_follows_its_script_and_learns_no_policy() {
    let sim = SimConfig::default();
    // Backward at a stall, else by compass sector: a choice that varies but draws nothing.
    let script: ScriptedPolicy = |f| if f.stall != 0 { 1 } else { [0, 2, 3][f.compass as usize % 3] };
    let mut a = SlotAgent::scripted_nav(NavAgent::Primitive, script, &cfg(4), &sim, 1, 0, 1).unwrap();
    let pose = PoseFrame::default();
    let mut cmd = MotorCommand::default();
    let basis = MotorBasis::from_sim(&sim);
    for (t, compass, stall) in [(0, 0, 0), (1, 1, 0), (2, 2, 1), (3, 2, 0)] {
        let f = FeatureFrame { compass, stall, ..frame(t, &[0.9, 0.1]) };
        assert!(a.act(&f, &pose, &mut cmd).is_none());
        let want = script(&f);
        assert_eq!((cmd.action, (cmd.v, cmd.omega)), (want as u16, basis.command(A0[want])));
    }
    let r = a.act(&frame(4, &[0.9, 0.1]), &pose, &mut cmd).expect("timeout after 4 steps");
    assert_eq!((r.steps, r.decisions, r.ret), (4, 4, -9.0), "one stall: −6, three steps: −1");
    assert_eq!(a.nav_learner().unwrap().states(), 0, "the learned policy never ran");
}
