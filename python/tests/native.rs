//! The Rust side's own logic: errors read as the CLI prints them. (The bindings themselves
//! are tested from Python, `tests/test_clusterfold.py`.)

use _native::error_message;

#[derive(Debug, thiserror::Error)]
#[error("the inner cause")]
struct Inner;

#[derive(Debug, thiserror::Error)]
#[error("outer")]
struct Outer(#[source] Inner);

#[derive(Debug, thiserror::Error)]
#[error(transparent)]
struct Transparent(#[from] Outer);

#[derive(Debug, thiserror::Error)]
#[error("reading: {0}")]
struct Quoting(#[source] Inner);

#[test]
fn causes_follow_the_message_once() {
    assert_eq!(error_message(&Outer(Inner)), "outer: the inner cause");
    // A transparent wrapper shows its cause's text: that text is not repeated.
    assert_eq!(
        error_message(&Transparent(Outer(Inner))),
        "outer: the inner cause"
    );
    // A message that already quotes its cause is left as it is.
    assert_eq!(error_message(&Quoting(Inner)), "reading: the inner cause");
}
