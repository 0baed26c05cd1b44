"""The paper's experiments (Section V): trial runner, metrics, sweeps, reproduction."""
