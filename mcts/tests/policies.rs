//! Hand-computed values of the selection formulas.

use mcts::{ChildStats, Puct, SelectContext, Selection, Ucb1, Ucb1Tuned};

fn close(a: f64, b: f64) {
    assert!((a - b).abs() < 1e-12, "{a} != {b}");
}

fn child(visits: u64, mean: f64, mean_sq: f64, prior: f64) -> ChildStats {
    ChildStats {
        visits,
        value: mean,
        mean,
        mean_sq,
        prior,
    }
}

#[test]
fn ucb1_unnormalized() {
    // N = 10, n = 4, sum = 2 -> mean 0.5.
    // ln 10 = 2.302585092994046; ln N / n = 0.5756462732485115; sqrt = 0.7587135...
    // c = sqrt 2: 0.5 + 1.4142135623730951 * 0.7587135 = 0.5 + 1.0729830131446738
    let ctx = SelectContext::new(10, 0.0, 1.0);
    let s = Ucb1::unnormalized(std::f64::consts::SQRT_2).score(&ctx, &child(4, 0.5, 0.3, 0.0));
    close(s, 1.5729830131446738);
}

#[test]
fn ucb1_normalizes_by_observed_range() {
    // Returns seen in [-10, 0]: mean -5 normalises to (-5 + 10) / 10 = 0.5, so the score is
    // the same 1.5729830131446738 as above.
    let ctx = SelectContext::new(10, -10.0, 0.0);
    let s = Ucb1::new(std::f64::consts::SQRT_2).score(&ctx, &child(4, -5.0, 25.3, 0.0));
    close(s, 1.5729830131446738);
    // Unnormalised on the same child: -5 + 1.0729830131446738.
    let s = Ucb1::unnormalized(std::f64::consts::SQRT_2).score(&ctx, &child(4, -5.0, 25.3, 0.0));
    close(s, -5.0 + 1.0729830131446738);
}

#[test]
fn ucb1_tuned_variance_capped_at_quarter() {
    // Range [0, 1]; N = 10, n = 4, mean 0.5, mean(X^2) = 0.3 -> variance 0.05.
    // ln N / n = 0.5756462732485115; sqrt(2 * 0.5756...) = 1.0729830131446738;
    // V = 0.05 + 1.0729830 = 1.1229830 > 1/4, so min(1/4, V) = 0.25;
    // score = 0.5 + 1 * sqrt(0.5756462732485115 * 0.25) = 0.5 + 0.3793567823462867.
    let ctx = SelectContext::new(10, 0.0, 1.0);
    let s = Ucb1Tuned::new(1.0).score(&ctx, &child(4, 0.5, 0.3, 0.0));
    close(s, 0.8793567823462867);
}

#[test]
fn ucb1_tuned_small_variance_normalized() {
    // Raw returns in [-2, 0]; the child has mean -1 (normalised 0.5) and raw variance 0.04
    // (mean(X^2) = 0.04 + 1 = 1.04), i.e. 0.04 / 2^2 = 0.01 in normalised units.
    // N = 20000, n = 10000: ln N / n = 9.903487552536127 / 10000 = 0.0009903487552536127;
    // sqrt(2 * that) = 0.04450502792390120; V = 0.01 + 0.0445050 = 0.0545050279239012 < 1/4;
    // score = 0.5 + sqrt(0.0009903487552536127 * 0.0545050279239012) = 0.5 + 0.0073470393...
    let ctx = SelectContext::new(20000, -2.0, 0.0);
    let s = Ucb1Tuned::new(1.0).score(&ctx, &child(10000, -1.0, 1.04, 0.0));
    assert!((s - 0.5073470393056999).abs() < 1e-9, "{s}");
}

#[test]
fn puct_value() {
    // Range [0, 2], value 0.5 -> Q = 0.25. N = 16 -> sqrt N = 4; n = 3; P = 0.25; c = 1.5:
    // 0.25 + 1.5 * 0.25 * 4 / (1 + 3) = 0.25 + 0.375 = 0.625.
    let ctx = SelectContext::new(16, 0.0, 2.0);
    let s = Puct::new(1.5).score(&ctx, &child(3, 0.5, 0.25, 0.25));
    close(s, 0.625);
    assert!(Puct::new(1.5).uses_priors());
    assert!(!Ucb1Tuned::default().uses_priors());
}

#[test]
fn empty_range_normalizes_to_half() {
    let ctx = SelectContext::new(1, 3.0, 3.0);
    close(ctx.normalize(3.0), 0.5);
    close(ctx.variance_scale(), 0.0);
}
