# paper: the paper's settings for the force-feedback policy (force15 on the summed marker forces):
# plain offline SAC with the authors' discount, 10 relabelled targets per episode within 0.5 of a path
# point, seen directly (no pilot), no rotation, no prior rule, and arrival within 0.03. The shipped
# recipes differ from it in what the defaults now are (learning/settings.py, swimmer/reward.py).
#   jellymission train --recipe missions/recipes/paper.yaml --out paper.pt
kind: policy
datasets: [../campaigns/shipped.h5]
state: force15
sensor: lagrangian
seed: 0
augmentation: {relabels: 10, half_width: 0.5, rotate: false, pilot_radius: null, prior: null}
reward: {done_distance: 0.03}
sac: {gamma: 0.99, prior_alpha: 0.1}
