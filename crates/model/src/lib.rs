//! softplan-model (being built).
