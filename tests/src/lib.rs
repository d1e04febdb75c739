//! Cross-process integration tests of the YaMoR simulator.
//!
//! The in-process runner's end-to-end tests live beside the `yamor` binary (`launch/tests/`);
//! this crate holds the tests that start whole multi-process runs (module, master and physics
//! processes over iceoryx2), each in a private iceoryx2 domain.
