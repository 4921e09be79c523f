//! Fuzzing the two text front doors with arbitrary Unicode: the URL hash and the
//! command line's setting flags. Whatever the input, the parser returns a
//! setting or a message — never a panic, never a setting that fails to build —
//! and a message is one line of bounded length. 12 288 cases in all.

#![allow(
    clippy::unwrap_used,
    reason = "test helpers outside #[test] functions unwrap too"
)]

use casimir::hash;
use casimir::native::cli::setting_from_args;
use proptest::prelude::*;

/// Text that looks like a setting: keys, numbers, separators, escapes and
/// arbitrary Unicode mixed.
fn hashlike() -> impl Strategy<Value = String> {
    let piece = prop_oneof![
        Just("case=".to_owned()),
        Just("x0=".to_owned()),
        Just("inertia=".to_owned()),
        Just("m0=".to_owned()),
        Just("gain=".to_owned()),
        Just("integrator=".to_owned()),
        Just("dt=".to_owned()),
        Just("rtol=".to_owned()),
        Just("&".to_owned()),
        Just(",".to_owned()),
        Just("%".to_owned()),
        Just("%e9".to_owned()),
        Just("1e308".to_owned()),
        Just("-1e-310".to_owned()),
        Just("III".to_owned()),
        "[0-9.e+-]{1,12}",
        "\\PC{0,8}",
        any::<String>(),
    ];
    prop::collection::vec(piece, 0..24).prop_map(|v| v.concat())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4096))]

    #[test]
    fn any_hash_gives_a_setting_and_bounded_messages(text in hashlike()) {
        let (raw, messages) = hash::parse(&text);
        prop_assert!(raw.build().is_ok(), "{text:?} gave an unbuildable setting");
        prop_assert!(messages.len() <= hash::MAX_NOTICES);
        for m in &messages {
            prop_assert!(!m.contains('\n'));
            prop_assert!(m.chars().count() < 400, "{} characters", m.chars().count());
        }
        // Whatever was parsed is written back to a hash that parses cleanly.
        let (again, notes) = hash::parse(&hash::format(&raw));
        prop_assert!(notes.is_empty(), "{notes:?}");
        prop_assert_eq!(again.build(), raw.build());
    }

    #[test]
    fn any_unicode_hash_is_safe(text in any::<String>()) {
        let (raw, _) = hash::parse(&text);
        prop_assert!(raw.build().is_ok());
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2048))]

    #[test]
    fn any_flag_values_give_a_setting_or_one_line(
        flag in prop::sample::select(vec!["--case", "--inertia", "--x0", "--m0", "--gain", "--integrator", "--dt", "--rtol", "--atol"]),
        value in hashlike(),
        other in prop::option::of((prop::sample::select(vec!["--case", "--m0", "--x0", "--gain"]), "\\PC{0,12}")),
    ) {
        let mut args = vec![format!("{flag}={value}")];
        if let Some((f, v)) = other {
            args.push(f.to_owned());
            args.push(v);
        }
        match setting_from_args(args.clone()) {
            Ok(setting) => prop_assert!(setting.body().is_ok(), "{args:?}"),
            Err(message) => {
                prop_assert!(!message.contains('\n'), "{message}");
                prop_assert!(message.chars().count() < 400);
                prop_assert!(!message.is_empty());
            }
        }
    }

    #[test]
    fn any_unicode_flag_value_is_safe(
        flag in prop::sample::select(vec!["--case", "--inertia", "--x0", "--m0", "--gain", "--integrator", "--dt", "--rtol", "--atol"]),
        value in any::<String>(),
    ) {
        let _ = setting_from_args(vec![flag.to_owned(), value]);
    }
}
