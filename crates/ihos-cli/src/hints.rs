//! The command line's hints on the library's messages: the library names settings (`s_q`,
//! exact depth, the CPU backend, …), which the scene file and the flags share; a message
//! printed here gets the flags that set what it names.

/// A setting as the library's messages name it, and the flag that sets it. A setting named as
/// advice (the CPU backend "evaluates in f64"), not in passing (a note that
/// the CPU backend is used), gets its flag; a flag is given once.
const FLAGS: [(&str, &str); 13] = [
    ("the GPU backend can be forced", "--backend gpu"),
    ("iHOS on the CPU backend", "--backend cpu"),
    ("the CPU backend evaluates", "--backend cpu"),
    ("the CPU backend measures", "--backend cpu"),
    ("the CPU backend and the exact method do", "--backend cpu"),
    ("every method on the CPU backend", "--backend cpu"),
    ("exact depth", "--depth exact"),
    ("the exact method", "--method exact"),
    ("s_q", "--sq"),
    ("n_s", "--ns"),
    ("allow_non_affine", "--allow-non-affine"),
    ("a GridFunction file", "--gf FILE.gf"),
    ("its solution: a .pyfrs file", "--soln FILE.pyfrs"),
];

/// `message` with the flags for the settings it names appended, `[flags: …]`; as it was
/// where it names none.
pub fn with_flags(message: &str) -> String {
    let flags: Vec<&str> = FLAGS
        .iter()
        .filter(|(setting, _)| names(message, setting))
        .map(|(_, flag)| *flag)
        .fold(Vec::new(), |mut flags, flag| {
            if !flags.contains(&flag) {
                flags.push(flag);
            }
            flags
        });
    if flags.is_empty() {
        message.to_owned()
    } else {
        format!("{message} [flags: {}]", flags.join(", "))
    }
}

/// Whether `message` names `setting` as a word of its own (`n_s`, not `n_s_x`).
fn names(message: &str, setting: &str) -> bool {
    let word = |c: char| c.is_alphanumeric() || c == '_';
    message.match_indices(setting).any(|(i, _)| {
        let before = message[..i].chars().next_back();
        let after = message[i + setting.len()..].chars().next();
        !before.is_some_and(word) && !after.is_some_and(word)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_flags_of_the_settings_a_message_names() {
        assert_eq!(
            with_flags("exact depth orders by the refined depth; a smaller s_q shrinks the quads"),
            "exact depth orders by the refined depth; a smaller s_q shrinks the quads [flags: --depth exact, --sq]"
        );
        assert_eq!(with_flags("nothing to set"), "nothing to set");
        assert_eq!(
            with_flags("using the CPU backend (the GPU backend can be forced)"),
            "using the CPU backend (the GPU backend can be forced) [flags: --backend gpu]"
        );
        assert_eq!(with_flags("n_s_max is no setting"), "n_s_max is no setting");
    }
}
