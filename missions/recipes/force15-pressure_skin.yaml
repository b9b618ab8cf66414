# force15-pressure_skin: the shipped force-feedback policy on the skin sensor (the traction on the outer face, which feels walls),
# learned on top of the heading rule (residual SAC, KL to the rule at weight 0.03) from the shipped
# and steered campaigns. Targets are relabelled and seen through a pilot 4 d0 away, as missions show
# them; 50k gradient steps take about 5 minutes on one core.
#   jellymission train --recipe missions/recipes/force15-pressure_skin.yaml --out force15-pressure_skin.pt
kind: policy
datasets: [../campaigns/shipped.h5, ../campaigns/steered.h5]
state: force15
sensor: pressure_skin
seed: 0
augmentation: {relabels: 20, half_width: 1.0, rotate: true, pilot_radius: 0.4, prior: heading}
reward: {done_distance: 0.1}
sac: {gamma: 0.95, prior_alpha: 0.03}
