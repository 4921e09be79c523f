//! The browser entry point (filled in by the web page work).
