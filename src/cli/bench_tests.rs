use super::*;

fn row(classify: &str, slices: u32, rmse: f64) -> Row {
    Row {
        case: "c".into(),
        path: "compute".into(),
        classify: classify.into(),
        target: "rgba32f".into(),
        slices,
        termination: 1.0,
        mode: "composite".into(),
        gpu_ms: 1.0,
        timing: "wall".into(),
        rmse,
        max_lsb: 0.0,
        alpha_max: 0.0,
        nan: 0,
    }
}

#[test]
fn findings_say_when_pre_integration_pays_and_when_not() {
    let pays = [
        row("post", 64, 0.1),
        row("post", 256, 0.03),
        row("preint", 64, 0.04),
    ];
    let f = findings(&pays);
    assert!(
        f[0].contains("pre-integrated at 64 slices") && f[0].contains("≈ post-classified at 256"),
        "{f:?}"
    );
    let not = [row("post", 64, 0.01), row("preint", 64, 0.02)];
    let f = findings(&not);
    assert!(f[0].contains("does not pay here"), "{f:?}");
    let beats = [row("post", 64, 0.1), row("preint", 64, 0.01)];
    assert!(findings(&beats)[0].contains("beats post-classified at every measured count"));
}
