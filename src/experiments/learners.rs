//! The learners the experiment compares, one list for the protocols ([`super::protocol`]) and
//! the experiment's defaults ([`super::pipeline::ExperimentConfig`]).

/// The learners of each protocol, by name and the model file's stem (`model-STEM.json`): the
/// paper's network, logistic regression and the random forest, on the paper's five features
/// and on the extended ones; then logistic regression and the network trained for the
/// decision by SPO+ and by PFYL (`agvplan train --loss`), on each feature set.
pub const LEARNERS: [(&str, &str); 14] = [
    ("NN", "mlp"),
    ("LR", "logistic"),
    ("Forest", "forest"),
    ("NN-ext", "mlp-extended"),
    ("LR-ext", "logistic-extended"),
    ("Forest-ext", "forest-extended"),
    ("LR-SPO+", "logistic-spo"),
    ("LR-PFYL", "logistic-pfyl"),
    ("LR-SPO+-ext", "logistic-extended-spo"),
    ("LR-PFYL-ext", "logistic-extended-pfyl"),
    ("NN-SPO+", "mlp-spo"),
    ("NN-PFYL", "mlp-pfyl"),
    ("NN-SPO+-ext", "mlp-extended-spo"),
    ("NN-PFYL-ext", "mlp-extended-pfyl"),
];
