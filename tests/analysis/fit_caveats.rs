//! Records a fit should question (issue 31, item 8), each a law about what the record can
//! be: a lattice's displacements stay within half the lattice (wrapped coordinates are
//! refused), sites are spaced as meta.json says, `size` is a whole number; and what the
//! fit is read with — an under-sampled record (a mode above Nyquist aliases), a periodic
//! record declared free (its opposite edges move as neighbours), k2 > k1 — is said in a
//! caveat. The two estimators are said to disagree only when they do.

use crate::common;
use common::Thermal;
use granlat::fit::caveats::{caveats, edge_ratio};
use granlat::scene::Boundary;
use granlat::trajectory::Trajectory;

fn thermal(boundary: &str, f_bz: f64) -> Trajectory {
    Thermal {
        size: 8,
        boundary,
        f_bz,
        ratio: 0.4,
        seed: 3,
        start_seed: 4,
        duration: 64.0,
    }
    .record(true)
}

/// A periodic record's coordinates wrapped into the box (a dump's x y instead of xu yu):
/// one site jumps by the box side n a. Refused by every fit, naming the sample and site.
#[test]
fn wrapped_coordinates_are_refused() {
    let mut t = thermal("periodic", 1.5);
    let w = 2 * t.sites_count();
    t.displacements[40 * w + 2 * 5] -= t.size as f64;
    for e in [
        granlat::fit::fit(&t).unwrap_err().to_string(),
        granlat::fit::fit_springs(&t).unwrap_err().to_string(),
    ] {
        assert!(
            e.contains("sample 40, site 5") && e.contains("xu yu"),
            "{e}"
        );
    }
}

/// sites.npy at twice meta.json's spacing, and a size of 16.5, are refused on reading.
#[test]
fn sites_and_size_must_match_meta_json() {
    let dir = tempfile::tempdir().unwrap();
    let t = thermal("periodic", 1.5);
    let path = dir.path().join("t");
    let wide = Trajectory {
        sites: t.sites.iter().map(|s| [2.0 * s[0], 2.0 * s[1]]).collect(),
        ..t.clone()
    };
    wide.write(&path).unwrap();
    let e = Trajectory::read(&path).unwrap_err().to_string();
    assert!(
        e.contains("lie 2 apart") && e.contains("spacing = 1"),
        "{e}"
    );
    t.write(&path).unwrap();
    let meta = std::fs::read_to_string(path.join("meta.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&meta).unwrap();
    let mut v = v.as_object().unwrap().clone();
    v.insert("size".into(), serde_json::json!(8.5));
    std::fs::write(path.join("meta.json"), serde_json::to_string(&v).unwrap()).unwrap();
    let e = Trajectory::read(&path).unwrap_err().to_string();
    assert!(
        e.contains("size = 8.5") && e.contains("whole number"),
        "{e}"
    );
}

/// The strobe must outpace the fastest mode: at 16 Hz a lattice with f_BZ = 9 Hz has
/// modes above the 8 Hz Nyquist frequency, and the fit says so; at f_BZ = 1.5 Hz (all
/// modes below 3 Hz) it does not.
#[test]
fn an_under_sampled_record_is_named() {
    let say = |t: &Trajectory| {
        let r = granlat::fit::fit(t).ok();
        let s = granlat::fit::fit_springs(t).ok();
        caveats(t, r.as_ref(), s.as_ref())
    };
    let slow = say(&thermal("periodic", 1.5));
    assert!(
        !slow.iter().any(|c| c.contains("under-sampled")),
        "{slow:?}"
    );
    let fast = say(&thermal("periodic", 9.0));
    assert!(fast.iter().any(|c| c.contains("under-sampled")), "{fast:?}");
}

/// Opposite edges of a periodic lattice are neighbours: their relative motion is a
/// bond's (ratio ≈ 1); a free lattice's edges are n − 1 sites apart (ratio well above
/// 1). A periodic record declared free is named.
#[test]
fn a_periodic_record_declared_free_is_named() {
    let periodic = thermal("periodic", 1.5);
    let free = thermal("free", 1.5);
    let (rp, rf) = (edge_ratio(&periodic).unwrap(), edge_ratio(&free).unwrap());
    assert!((0.8..1.25).contains(&rp), "periodic edge ratio {rp}");
    assert!(rf > 3.0, "free edge ratio {rf}");
    let declared_free = Trajectory {
        boundary: Boundary::Free,
        ..periodic
    };
    let s = granlat::fit::fit_springs(&declared_free).ok();
    let c = caveats(&declared_free, None, s.as_ref());
    assert!(c.iter().any(|c| c.contains("looks periodic")), "{c:?}");
    let s = granlat::fit::fit_springs(&free).ok();
    let c = caveats(&free, None, s.as_ref());
    assert!(!c.iter().any(|c| c.contains("looks")), "{c:?}");
}

/// A thermal record fitted well carries no caveat, and its two f_BZ estimates are not
/// said to disagree (the flag means only that: more than 3 combined σ apart).
#[test]
fn a_good_thermal_record_has_no_caveat() {
    let t = thermal("periodic", 1.5);
    let r = granlat::fit::fit(&t).unwrap();
    let s = granlat::fit::fit_springs(&t).unwrap();
    let c = caveats(&t, Some(&r), Some(&s));
    assert!(c.is_empty(), "{c:?}");
    let apart = (r.f_bz.value - r.f_bz_equipartition.value).abs()
        / r.f_bz.stderr.hypot(r.f_bz_equipartition.stderr);
    assert_eq!(r.disagree, apart > 3.0);
}
