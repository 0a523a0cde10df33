//! SUMO through libsumo, in-process via pyo3: the only module where pyo3 and libsumo appear.
