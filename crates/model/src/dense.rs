//! PLACEHOLDER: the dense oracle is being written.
