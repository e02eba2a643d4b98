//! softplan-sim (work in progress).
