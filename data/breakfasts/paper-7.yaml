# Table I of the paper: the seven breakfast options taught in Experiment 1.
schema_version: 1
breakfasts:
  - {name: milk-in-a-cup,          items: [milk, cup]}
  - {name: milk-and-banana,        items: [milk, cup, banana]}
  - {name: cereal-with-milk,       items: [milk, cereal, spoon, bowl]}
  - {name: banana-cereal,          items: [banana, milk, cereal, spoon, bowl]}
  - {name: honey-cereal,           items: [honey, milk, cereal, spoon, bowl]}
  - {name: honey-milk,             items: [honey, milk, cup]}
  - {name: fruit-plate,            items: [apple, orange, banana]}
