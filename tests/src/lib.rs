//! Shared fixtures for softplan's workspace-level integration tests.
