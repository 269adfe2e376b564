# One policy for every gait row of the paper's tables: each env draws one of these at every episode
# start (equal weights unless gait.weights says otherwise) and follows its contact sequence; `none` is
# the row without a reference. Evaluation covers every member.
name: all
label: One policy for all gaits
gaits: [canter, half_bound, pace, rotary_gallop, trot, none]
