//! Bad environment and flags are refused before any DDS socket opens: exit 2 with the
//! value that was wrong, instead of a silent default or a panic.

mod common;

use std::process::Command;

const ACF: &str = env!("CARGO_BIN_EXE_acf");

fn params(file: &str) -> String {
    format!("{}/params/{file}", env!("CARGO_MANIFEST_DIR"))
}

/// ROS_DOMAIN_ID that is not a domain id (a typo, a negative, above ROS 2's 232) stops
/// `acf run` over DDS with exit 2, instead of joining domain 0 and whatever loop runs
/// there.
#[test]
fn invalid_ros_domain_id_is_refused() {
    for bad in ["abc", "-1", "300", "1.5"] {
        let o = Command::new(ACF)
            .args(["run", "--quiet"])
            .arg(params("mu030_qs_uniform.yaml"))
            .env("ROS_DOMAIN_ID", bad)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "ROS_DOMAIN_ID={bad}: {err}");
        assert!(
            err.contains("ROS_DOMAIN_ID") && err.contains(bad),
            "ROS_DOMAIN_ID={bad}: {err}"
        );
    }
    common::fault_case(
        "rogue inputs",
        "invalid ROS_DOMAIN_ID (abc, -1, 300, 1.5): exit 2 naming it",
        &[("rogue_tried", 4), ("rogue_refused", 4)],
    );
}

/// `acf bag play --rate` outside 0.001..1000 (0: as fast as possible) is a usage error
/// naming the value: 1e-30 used to overflow the waits and panic, NaN and negative rates
/// played flat out.
#[test]
fn bag_play_rate_out_of_range_is_refused() {
    for bad in ["1e-30", "nan", "-1", "inf", "fast"] {
        let o = Command::new(ACF)
            .args(["bag", "play", "no-such-bag", "--rate", bad])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "--rate {bad}: {err}");
        assert!(
            err.contains("--rate") && err.contains(bad),
            "--rate {bad}: {err}"
        );
    }
    common::fault_case(
        "rogue inputs",
        "acf bag play --rate 1e-30, nan, -1, inf, fast: exit 2 naming it",
        &[("rogue_tried", 5), ("rogue_refused", 5)],
    );
}
