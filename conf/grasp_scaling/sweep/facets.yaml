# @package _global_
# Fig. 5-11: 10 to 100 facets with 4 contacts, 5 random starts per point.
sweep: facets
hydra:
  sweeper:
    params:
      num_contacts: "4"
      num_facets: 10,20,30,40,50,60,70,80,90,100
      seed: 0,1,2,3,4
