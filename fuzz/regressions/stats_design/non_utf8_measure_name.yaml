factors:
  - name: condition
    levels: [L1, L2, L3@]
measures: [tim¬e]
ratings:
  - {name: likert, min: 1, max: 9}
