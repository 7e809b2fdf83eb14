//! Plant populations: exact settle times member by member against direct simulation,
//! reproducible draws, and honest summaries (unstable and never-settling members counted
//! and listed, not dropped).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use seekbench::{
    family::{Distribution, Draw, Population},
    inverse::{Arch, PerArch},
    population::{MemberStatus, PopulationRun},
    preset::{self, BUILTIN},
    seek::SettleTime,
    study::{CaseLoop, Study},
};

fn disk_drive() -> Study {
    let (_, text) = BUILTIN.iter().find(|(i, _)| *i == "disk-drive").unwrap();
    preset::load_str(text).unwrap()
}

#[test]
fn every_member_and_td_matches_direct_simulation() {
    let s = disk_drive();
    let pop = s
        .population()
        .cloned()
        .expect("disk-drive declares a population");
    let result = PopulationRun::new(&s, &pop).run(200, 28);
    assert_eq!(result.members.len(), 200);
    let mut checked = 0;
    for m in result.members.iter() {
        let sweeps = PopulationRun::new(&s, &pop).member_sweep(m.index).unwrap();
        let plant = pop.member(m.index, s.family(), s.fs()).plant.unwrap();
        let cl = CaseLoop::new(&plant, s.design().compensator().expect("a loop")).unwrap();
        for arch in Arch::ALL {
            for (j, &td) in s.sweep_values().iter().enumerate() {
                let direct = s.seek_on(&cl, arch, td).settle;
                assert_eq!(
                    direct, sweeps[arch][j],
                    "member {} {arch:?} td {td}",
                    m.index
                );
                checked += 1;
            }
            assert_eq!(m.min[arch], sweeps[arch].iter().copied().min().unwrap());
            assert_eq!(m.at_value[arch], sweeps[arch][28]);
        }
    }
    assert_eq!(checked, 200 * 29 * 2);
}

#[test]
fn draws_are_reproducible_from_the_seed() {
    let s = disk_drive();
    let pop = s.population().cloned().unwrap();
    let a = pop.member(0, s.family(), s.fs());
    let b = pop.member(0, s.family(), s.fs());
    assert_eq!(a, b);
    // ChaCha8, seed 2006, stream 0: pinned so that a change of generator shows.
    let (name, hz) = &a.params[0];
    assert_eq!(name.key(), "mode0.hz");
    assert!((40.0..=140.0).contains(hz));
    assert_eq!(
        format!("{hz:.9}"),
        "119.220854552",
        "the first draw of seed 2006 moved"
    );
    // Members do not depend on how many are drawn, nor on their order.
    let r1 = PopulationRun::new(&s, &pop).run(50, 28);
    let r2 = PopulationRun::new(&s, &pop).run(80, 28);
    assert_eq!(r1.members[..], r2.members[..50]);
    // The whole uniform range is used.
    let hz: Vec<f64> = (0..2000)
        .map(|i| pop.member(i, s.family(), s.fs()).params[0].1)
        .collect();
    let (lo, hi) = hz
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
    assert!(
        lo < 41.0 && hi > 139.0 && lo >= 40.0 && hi <= 140.0,
        "{lo} {hi}"
    );
}

#[test]
fn unstable_and_unsettled_members_are_counted_and_listed() {
    let s = disk_drive();
    // Gains up to 6× destabilize part of the population (the nominal has 8 dB of margin).
    let pop = Population {
        count: 300,
        seed: 7,
        draws: vec![Draw::Gain(Distribution::Uniform { lo: 0.5, hi: 6.0 })],
        variants: None,
        base: None,
    };
    let r = PopulationRun::new(&s, &pop).run(300, 28);
    let unstable = r
        .members
        .iter()
        .filter(|m| m.status == MemberStatus::Unstable)
        .count();
    assert!(unstable > 0 && unstable < 300, "{unstable}");
    for m in r
        .members
        .iter()
        .filter(|m| m.status == MemberStatus::Unstable)
    {
        assert_eq!(
            m.min,
            PerArch::new(SettleTime::NotSettled, SettleTime::NotSettled)
        );
        assert!(
            m.params[0].1 > 2.0,
            "member {} unstable at gain {}",
            m.index,
            m.params[0].1
        );
    }
    let troubled = r.troubled();
    assert!(troubled.len() >= unstable);
    for a in Arch::ALL {
        let st = &r.min_stats[a];
        assert_eq!(st.count, 300);
        assert_eq!(
            st.settled,
            r.members.iter().filter(|m| m.min[a].is_settled()).count()
        );
        assert!(st.settled <= 300 - unstable);
        // More than 5 % never settle: the 95th percentile reads "not settled".
        if 300 - st.settled > 15 {
            assert_eq!(st.p95, SettleTime::NotSettled);
        }
        assert_eq!(st.worst, SettleTime::NotSettled);
    }
    let c = r.cli_vs_pi;
    // Unstable members are compared with nothing: they are never "equal".
    assert_eq!(c.not_compared, unstable);
    assert_eq!(c.better + c.equal + c.worse + c.not_compared, 300);
}

#[test]
fn a_population_member_is_a_physical_plant_not_renormalized() {
    let s = disk_drive();
    let pop = s.population().cloned().unwrap();
    for i in 0..20 {
        let m = pop.member(i, s.family(), s.fs());
        let p = m.plant.unwrap();
        // Same numerator and gain as the nominal: only the pivot mode's poles move.
        assert_eq!(p.zeros, s.design().nominal().zeros);
        assert_eq!(p.gain, s.design().nominal().gain);
        assert_eq!(p.delay, s.design().nominal().delay);
        let hz = m.params[0].1;
        // The DC gain scales as (90/hz)² × the 5 kHz mode's: a shifted pivot mode.
        let ratio = p.dc_gain() / s.design().nominal().dc_gain();
        let w = |f: f64| {
            let w = std::f64::consts::TAU * f / s.fs();
            let r = (-0.3 * w).exp();
            1.0 - 2.0 * r * (w * (1.0 - 0.09_f64).sqrt()).cos() + r * r
        };
        assert!((ratio - w(90.0) / w(hz)).abs() < 1e-9 * ratio, "member {i}");
    }
}
