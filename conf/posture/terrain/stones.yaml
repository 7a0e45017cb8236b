# One stepping stone per foot (Sec. 5.4.2): a frustum with a 6 cm square top at 5 cm height
# and four slanted sides down to an 18 cm square, centred under the foot's nominal position;
# every facet shrunk by 30 % for the facet search (Eq. 5.34-5.36). Initial stance: feet at
# the top centres, CoM pushed towards the left feet (a poor stance).
name: stones
ground_mu: 0.8
stones:
  top_half: 0.03
  bottom_half: 0.09
  height: 0.05
  shrink: 0.3
  centres: null        # null: under the feet's nominal positions
com_offset: [0.03, 0.11]
