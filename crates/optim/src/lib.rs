//! softplan-optim: the optimizer plugin layer (being built).
