//! Refining an envelope at arbitrary points keeps it a relaxation of `w = u·v` over the whole
//! box, makes it exact along every breakpoint, and never increases its largest error.

use mico_dsl::bilinear::{Envelope, Partition};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, rng_seed: proptest::test_runner::RngSeed::Fixed(5), ..ProptestConfig::default() })]
    #[test]
    fn refined_envelopes_contain_the_surface(
        ulo in -2.0f64..0.5, uw in 0.01f64..3.0, vlo in -2.0f64..0.5, vw in 0.01f64..3.0,
        pieces in 1usize..5, split in any::<bool>(),
        cuts in proptest::collection::vec(0.0f64..1.0, 1..12),
        samples in proptest::collection::vec((0.0f64..1.0, 0.0f64..1.0), 40),
    ) {
        let (uhi, vhi) = (ulo + uw, vlo + vw);
        let mut env = Envelope::new((ulo, uhi), (vlo, vhi), &Partition::Uniform(pieces), split).unwrap();
        let mut last_error = env.max_error();
        for c in cuts {
            let u_star = ulo + c * uw;
            env.split_u_at(u_star);
            // Rebuilding from the refined breakpoints gives the same envelope (what exact mode does).
            let rebuilt = Envelope::new((ulo, uhi), (vlo, vhi), &Partition::Breakpoints(env.u_breaks.clone()), split).unwrap();
            prop_assert_eq!(&rebuilt.u_breaks, &env.u_breaks);
            prop_assert!(env.max_error() <= last_error + 1e-15);
            last_error = env.max_error();
            for &(a, b) in &samples {
                let (u, v) = (ulo + a * uw, vlo + b * vw);
                prop_assert!(env.violation(u, v, u * v) <= 1e-12, "surface point ({u}, {v}) cut off");
            }
            // Exact along the new breakpoint: only w = u*·v is allowed there.
            for &(_, b) in &samples {
                let v = vlo + b * vw;
                let gap = 1e-3 * (1.0 + (u_star * v).abs());
                prop_assert!(env.violation(u_star, v, u_star * v + gap) > 0.0 || env.error_at(u_star, v) <= 1e-12);
                prop_assert!(env.error_at(u_star, v) <= 1e-12);
            }
        }
    }
}
