# @package _global_
# Fig. 5-9 / 5-10: 3 to 10 contacts on a 30-facet polyhedron, 5 random starts per point.
sweep: contacts
hydra:
  sweeper:
    params:
      num_contacts: 3,4,5,6,7,8,9,10
      num_facets: "30"
      seed: 0,1,2,3,4
