duration_s: .nan
seed: 1e400
vehicles: [{id: -1}, {id: 99999999999999999999}]
