//! `largest_peaks` against the scan of every member.

use std::sync::atomic::{AtomicUsize, Ordering};

use super::basis::Basis;
use super::*;
use crate::seek::{Profile, Shape, Trajectory};
use crate::study::convolution::{suffix_envelope_about_into, suffix_envelope_about_last_into};

/// A member's plant input of a unit step: a decaying oscillation about `final`, its
/// pole and frequency moved by `a` and `b` (two directions of scatter), plus a
/// small member-specific ripple the basis cannot hold.
fn unit(a: f64, b: f64, ripple: f64, n: usize) -> Vec<f64> {
    let rho = 0.82 + 0.08 * a;
    let w = 0.9 + 0.4 * b;
    (0..n)
        .map(|k| {
            let k = k as f64;
            0.3 + 40.0 * rho.powf(k) * (w * k + 0.2).sin()
                + ripple * (0.37 * k * (1.0 + a)).cos() * 0.9_f64.powf(k)
        })
        .collect()
}

fn over_the_rule(unit: Vec<f64>) -> PlantInput {
    let mut envelope = Vec::new();
    suffix_envelope_about_last_into(&unit, &mut envelope);
    PlantInput {
        final_value: unit.last().copied().unwrap_or(0.0),
        unit,
        envelope,
        short: false,
    }
}

fn over_a_short_horizon(unit: Vec<f64>, final_value: f64, floor: f64) -> PlantInput {
    let mut envelope = Vec::new();
    suffix_envelope_about_into(&unit, final_value, floor, &mut envelope);
    PlantInput {
        unit,
        envelope,
        final_value,
        short: true,
    }
}

fn trajectories() -> Vec<Taps> {
    let shapes = [
        Shape::BangBang,
        Shape::SCurve { jerk_fraction: 0.3 },
        Shape::MinimumJerk,
    ];
    let mut taps = Vec::new();
    for shape in shapes {
        for duration in [0.0, 1.0, 2.5, 6.0, 13.3, 30.0, 90.0] {
            taps.push(Taps::of(&Trajectory {
                profile: Profile::new(shape),
                distance: -1.7,
                duration,
            }));
        }
    }
    taps
}

/// Every member scanned.
fn brute_force(taps: &Taps, inputs: &[Option<&PlantInput>], full: &[PlantInput]) -> f64 {
    inputs
        .iter()
        .zip(full)
        .filter_map(|(p, f)| {
            p.map(|p| {
                p.peak(taps)
                    .unwrap_or_else(|| peak_by_convolution(&f.unit, &f.envelope, taps))
            })
        })
        .fold(0.0, f64::max)
}

/// [`largest_peaks`] (every input over the rule's horizon), each the same bits as
/// scanning every member.
fn assert_every_members_scan(
    taps: &[Taps],
    inputs: &[Option<&PlantInput>],
    members: &[PlantInput],
) -> Vec<f64> {
    let fast = largest_peaks(taps, inputs, |_| None);
    for (t, p) in taps.iter().zip(&fast) {
        assert_eq!(p.to_bits(), brute_force(t, inputs, members).to_bits());
    }
    fast
}

fn population(count: usize, ripple: f64, n: usize) -> Vec<PlantInput> {
    (0..count)
        .map(|m| {
            let a = ((m * 37) % count) as f64 / count as f64 - 0.5;
            let b = ((m * 11) % 7) as f64 / 7.0 - 0.5;
            over_the_rule(unit(a, b, ripple, n - (m % 5)))
        })
        .collect()
}

#[test]
fn the_largest_peak_is_every_members_scan_and_fewer_are_scanned() {
    let taps = trajectories();
    for ripple in [0.0, 1e-3, 0.5] {
        let members = population(80, ripple, 200);
        let mut inputs: Vec<Option<&PlantInput>> = members.iter().map(Some).collect();
        // Members without a stable loop take no part.
        inputs[3] = None;
        inputs[41] = None;
        let basis = Basis::new(&inputs, 256);
        let exact = |i: usize, t: &Taps| inputs[i].and_then(|p| p.peak(t)).unwrap_or(0.0);
        let mut scanned = 0;
        for t in &taps {
            let (peak, count) = largest_peak(t, &inputs, &basis, &exact);
            assert_eq!(
                peak.to_bits(),
                brute_force(t, &inputs, &members).to_bits(),
                "ripple {ripple}, L {}",
                t.last_index()
            );
            scanned += count;
        }
        let all = taps.len() * (inputs.len() - 2);
        assert!(
            scanned < all / 2,
            "ripple {ripple}: {scanned} of {all} scanned"
        );
        assert_every_members_scan(&taps, &inputs, &members);
    }
}

#[test]
fn identical_members_tie_and_still_give_the_scan() {
    let taps = trajectories();
    let members: Vec<PlantInput> = (0..20)
        .map(|_| over_the_rule(unit(0.1, 0.2, 0.0, 150)))
        .collect();
    let inputs: Vec<Option<&PlantInput>> = members.iter().map(Some).collect();
    assert_every_members_scan(&taps, &inputs, &members);
}

#[test]
fn a_member_not_finite_makes_the_peak_infinite() {
    let taps = trajectories();
    let mut members = population(30, 1e-3, 120);
    members[7].unit[12] = f64::NAN;
    let inputs: Vec<Option<&PlantInput>> = members.iter().map(Some).collect();
    let fast = assert_every_members_scan(&taps, &inputs, &members);
    // The scans that read the sample report it, as scanning every member does.
    assert!(fast.contains(&f64::INFINITY));
    assert_eq!(largest_peaks(&taps, &[], |_| None), vec![0.0; taps.len()]);
}

#[test]
fn a_short_horizon_that_cannot_prove_a_peak_is_taken_over_the_rule() {
    let taps = trajectories();
    let n = 60;
    let full = population(40, 1e-3, 300);
    // Short horizons of the same signals, each bounded past its end: member 5's
    // bound too loose to prove anything, the others' tight.
    let short: Vec<PlantInput> = full
        .iter()
        .enumerate()
        .map(|(m, f)| {
            let fin = f.unit[f.unit.len() - 1];
            let floor = if m == 5 { 1e3 } else { f.envelope[n] };
            over_a_short_horizon(f.unit[..n].to_vec(), fin, floor)
        })
        .collect();
    let inputs: Vec<Option<&PlantInput>> = short.iter().map(Some).collect();
    let asked: Vec<AtomicUsize> = (0..full.len()).map(|_| AtomicUsize::new(0)).collect();
    let fast = largest_peaks(&taps, &inputs, |i| {
        asked[i].fetch_add(1, Ordering::Relaxed);
        Some(full[i].clone())
    });
    let asked: Vec<usize> = asked.iter().map(|a| a.load(Ordering::Relaxed)).collect();
    assert_eq!(
        asked[5], 1,
        "the member that proves nothing is asked for, once"
    );
    assert!(asked.iter().all(|&a| a <= 1), "{asked:?}");
    for (t, p) in taps.iter().zip(&fast) {
        assert_eq!(p.to_bits(), brute_force(t, &inputs, &full).to_bits());
        assert!(p.is_finite());
    }
}
