# baseline12-contact: missions/recipes/baseline12.yaml with the contact campaign added (the bell held, pushed off and slowed
# by walls with the repulsion on), so that the policy has seen contact, where a force sensor can tell it
# something. Otherwise the same recipe.  jellymission train --recipe missions/recipes/baseline12-contact.yaml --out baseline12-contact.pt
kind: policy
datasets: [../campaigns/shipped.h5, ../campaigns/steered.h5, ../campaigns/contact.h5]
state: baseline12
sensor: pressure_skin
seed: 0
augmentation: {relabels: 20, half_width: 1.0, rotate: true, pilot_radius: 0.4, prior: heading}
reward: {done_distance: 0.1}
sac: {gamma: 0.95, prior_alpha: 0.03}
