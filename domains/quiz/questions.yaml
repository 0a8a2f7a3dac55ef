# Quiz question bank for the flexhrl quiz domain (the robot quiz game of Cuayáhuitl et al. 2014).
#
# Written for the flexhrl project (not copied from any source); the questions follow the style
# of the paper's Table V: a one-sentence question and three or four short choices, read out as
# "1 ..., 2 ..., 3 ...".
#
# Format (loaded and validated by flexhrl_cli.dialogue.questions.load_questions):
#   topics: [...]              # the topics below may use
#   questions:
#     - id: sci-001            # unique, <topic prefix>-<number>
#       topic: science         # science, literature, history, geography, health, art, music,
#                              # sports or cinema
#       question: "...?"       # one sentence ending in "?"
#       choices: ["a", "b", "c"]   # 3 or 4 distinct, non-empty strings (always quoted)
#       answer: 1              # 0-based index of the one correct choice
#
# Facts are meant to be uncontroversial and stable over time; questions about current record
# holders, office holders or disputed facts are deliberately left out.

topics: [science, literature, history, geography, health, art, music, sports, cinema]

questions:

  # ----------------------------------------------------------------------------- science
  - id: sci-001
    topic: science
    question: "Which gas do plants take in from the air for photosynthesis?"
    choices: ["Carbon dioxide", "Oxygen", "Nitrogen", "Helium"]
    answer: 0
  - id: sci-002
    topic: science
    question: "What is the chemical symbol for gold?"
    choices: ["Au", "Ag", "Gd"]
    answer: 0
  - id: sci-003
    topic: science
    question: "Which planet is closest to the Sun?"
    choices: ["Venus", "Mars", "Mercury", "Earth"]
    answer: 2
  - id: sci-004
    topic: science
    question: "How many legs does a spider have?"
    choices: ["Six", "Eight", "Ten"]
    answer: 1
  - id: sci-005
    topic: science
    question: "At what temperature in degrees Celsius does water boil at sea level?"
    choices: ["120", "90", "110", "100"]
    answer: 3
  - id: sci-006
    topic: science
    question: "Which planet is known as the Red Planet?"
    choices: ["Mars", "Jupiter", "Saturn"]
    answer: 0
  - id: sci-007
    topic: science
    question: "Which force keeps the planets in orbit around the Sun?"
    choices: ["Magnetism", "Friction", "Gravity", "Electricity"]
    answer: 2
  - id: sci-008
    topic: science
    question: "Which of these natural materials is the hardest?"
    choices: ["Granite", "Diamond", "Quartz", "Iron"]
    answer: 1
  - id: sci-009
    topic: science
    question: "Which scientist developed the theory of general relativity?"
    choices: ["Niels Bohr", "Isaac Newton", "Galileo Galilei", "Albert Einstein"]
    answer: 3
  - id: sci-010
    topic: science
    question: "What is the largest planet in our solar system?"
    choices: ["Jupiter", "Saturn", "Neptune"]
    answer: 0
  - id: sci-011
    topic: science
    question: "Which particle in an atom carries a negative electric charge?"
    choices: ["Proton", "Neutron", "Electron"]
    answer: 2
  - id: sci-012
    topic: science
    question: "What is the common name of the compound H2O?"
    choices: ["Salt", "Ammonia", "Hydrogen peroxide", "Water"]
    answer: 3
  - id: sci-013
    topic: science
    question: "Which naturalist proposed the theory of evolution by natural selection?"
    choices: ["Charles Darwin", "Gregor Mendel", "Louis Pasteur", "Marie Curie"]
    answer: 0
  - id: sci-014
    topic: science
    question: "At what temperature in degrees Fahrenheit does water freeze?"
    choices: ["0", "32", "100", "212"]
    answer: 1
  - id: sci-015
    topic: science
    question: "Which gas makes up most of the air in Earth's atmosphere?"
    choices: ["Oxygen", "Carbon dioxide", "Nitrogen", "Argon"]
    answer: 2
  - id: sci-016
    topic: science
    question: "Which planet is famous for its large, bright ring system?"
    choices: ["Venus", "Mercury", "Saturn"]
    answer: 2

  # -------------------------------------------------------------------------- literature
  - id: lit-001
    topic: literature
    question: "Who wrote the play Romeo and Juliet?"
    choices: ["Charles Dickens", "William Shakespeare", "Jane Austen", "Mark Twain"]
    answer: 1
  - id: lit-002
    topic: literature
    question: "Who wrote the novel Pride and Prejudice?"
    choices: ["Jane Austen", "Emily Brontë", "Mary Shelley"]
    answer: 0
  - id: lit-003
    topic: literature
    question: "Who wrote the novel Don Quixote?"
    choices: ["Lope de Vega", "Jorge Luis Borges", "Miguel de Cervantes", "Gabriel García Márquez"]
    answer: 2
  - id: lit-004
    topic: literature
    question: "Who wrote the novel Nineteen Eighty-Four, with its all-seeing Big Brother?"
    choices: ["Aldous Huxley", "Ray Bradbury", "George Orwell"]
    answer: 2
  - id: lit-005
    topic: literature
    question: "In which language was the ancient epic poem the Iliad composed?"
    choices: ["Latin", "Ancient Greek", "Hebrew", "Sanskrit"]
    answer: 1
  - id: lit-006
    topic: literature
    question: "Who wrote the novel One Hundred Years of Solitude?"
    choices: ["Mario Vargas Llosa", "Isabel Allende", "Pablo Neruda", "Gabriel García Márquez"]
    answer: 3
  - id: lit-007
    topic: literature
    question: "Which author created the detective Sherlock Holmes?"
    choices: ["Arthur Conan Doyle", "Agatha Christie", "Edgar Allan Poe", "Raymond Chandler"]
    answer: 0
  - id: lit-008
    topic: literature
    question: "Who wrote the novel War and Peace?"
    choices: ["Fyodor Dostoevsky", "Anton Chekhov", "Leo Tolstoy"]
    answer: 2
  - id: lit-009
    topic: literature
    question: "Which author created the Belgian detective Hercule Poirot?"
    choices: ["Agatha Christie", "Dorothy L. Sayers", "Arthur Conan Doyle"]
    answer: 0
  - id: lit-010
    topic: literature
    question: "Who wrote the Divine Comedy, with its journey through Hell, Purgatory and Paradise?"
    choices: ["Petrarch", "Giovanni Boccaccio", "Dante Alighieri", "Virgil"]
    answer: 2
  - id: lit-011
    topic: literature
    question: "Who wrote the novel Moby-Dick about the hunt for a white whale?"
    choices: ["Herman Melville", "Nathaniel Hawthorne", "Mark Twain", "Jack London"]
    answer: 0
  - id: lit-012
    topic: literature
    question: "In the Harry Potter books, which school of magic does Harry attend?"
    choices: ["Durmstrang", "Hogwarts", "Beauxbatons"]
    answer: 1
  - id: lit-013
    topic: literature
    question: "Who wrote The Adventures of Tom Sawyer?"
    choices: ["Charles Dickens", "Jules Verne", "Robert Louis Stevenson", "Mark Twain"]
    answer: 3
  - id: lit-014
    topic: literature
    question: "Who wrote the novel Frankenstein?"
    choices: ["Bram Stoker", "Mary Shelley", "Edgar Allan Poe"]
    answer: 1
  - id: lit-015
    topic: literature
    question: "Who wrote the novel Les Misérables?"
    choices: ["Victor Hugo", "Émile Zola", "Gustave Flaubert", "Honoré de Balzac"]
    answer: 0
  - id: lit-016
    topic: literature
    question: 'Which Shakespeare play contains the line "To be, or not to be"?'
    choices: ["Macbeth", "Othello", "Hamlet", "King Lear"]
    answer: 2
  - id: lit-017
    topic: literature
    question: "Who wrote the novel Oliver Twist?"
    choices: ["Thomas Hardy", "Charles Dickens", "George Eliot"]
    answer: 1
  - id: lit-018
    topic: literature
    question: "Who wrote the novel Dracula?"
    choices: ["Oscar Wilde", "Mary Shelley", "H. P. Lovecraft", "Bram Stoker"]
    answer: 3

  # ----------------------------------------------------------------------------- history
  - id: his-001
    topic: history
    question: "In which year did the Second World War end?"
    choices: ["1943", "1945", "1947", "1950"]
    answer: 1
  - id: his-002
    topic: history
    question: "Who was the first President of the United States?"
    choices: ["Thomas Jefferson", "Abraham Lincoln", "George Washington", "John Adams"]
    answer: 2
  - id: his-003
    topic: history
    question: "In which year did Christopher Columbus first reach the Americas?"
    choices: ["1492", "1500", "1453", "1519"]
    answer: 0
  - id: his-004
    topic: history
    question: "Which ancient civilization built the great pyramids of Giza?"
    choices: ["The Romans", "The Greeks", "The Persians", "The Egyptians"]
    answer: 3
  - id: his-005
    topic: history
    question: "Who was the first person to walk on the Moon?"
    choices: ["Buzz Aldrin", "Yuri Gagarin", "Neil Armstrong"]
    answer: 2
  - id: his-006
    topic: history
    question: "In which year did the Berlin Wall fall?"
    choices: ["1987", "1989", "1991", "1993"]
    answer: 1
  - id: his-007
    topic: history
    question: "Which Roman city was buried by the eruption of Mount Vesuvius in 79 AD?"
    choices: ["Pompeii", "Carthage", "Ravenna"]
    answer: 0
  - id: his-008
    topic: history
    question: "Who was the first emperor of Rome?"
    choices: ["Julius Caesar", "Augustus", "Nero", "Caligula"]
    answer: 1
  - id: his-009
    topic: history
    question: "Which ship sank on its maiden voyage in 1912 after hitting an iceberg?"
    choices: ["Lusitania", "Britannic", "Titanic"]
    answer: 2
  - id: his-010
    topic: history
    question: "Which French military leader crowned himself emperor in 1804?"
    choices: ["Louis XIV", "Charles de Gaulle", "Napoleon Bonaparte"]
    answer: 2
  - id: his-011
    topic: history
    question: "Which country gave the Statue of Liberty to the United States?"
    choices: ["France", "United Kingdom", "Spain", "Italy"]
    answer: 0
  - id: his-012
    topic: history
    question: "Who was the first human to travel into space, in 1961?"
    choices: ["Alan Shepard", "John Glenn", "Yuri Gagarin", "Neil Armstrong"]
    answer: 2
  - id: his-013
    topic: history
    question: "In which year did the French Revolution begin with the storming of the Bastille?"
    choices: ["1776", "1789", "1815", "1848"]
    answer: 1
  - id: his-014
    topic: history
    question: "Which empire was founded by Genghis Khan?"
    choices: ["The Ottoman Empire", "The Mongol Empire", "The Persian Empire"]
    answer: 1
  - id: his-015
    topic: history
    question: "Who was the principal author of the United States Declaration of Independence?"
    choices: ["Benjamin Franklin", "George Washington", "John Adams", "Thomas Jefferson"]
    answer: 3
  - id: his-016
    topic: history
    question: "Which civilization built the mountain city of Machu Picchu?"
    choices: ["The Aztecs", "The Inca", "The Maya"]
    answer: 1
  - id: his-017
    topic: history
    question: "In which year did the First World War begin?"
    choices: ["1914", "1918", "1905", "1939"]
    answer: 0
  - id: his-018
    topic: history
    question: "Which English queen reigned from 1558 to 1603?"
    choices: ["Mary I", "Victoria", "Elizabeth I", "Anne"]
    answer: 2
  - id: his-019
    topic: history
    question: "Which South African leader was released from prison in 1990 after 27 years?"
    choices: ["Nelson Mandela", "Desmond Tutu", "Thabo Mbeki"]
    answer: 0

  # --------------------------------------------------------------------------- geography
  - id: geo-001
    topic: geography
    question: "What is the capital city of Australia?"
    choices: ["Sydney", "Melbourne", "Canberra", "Perth"]
    answer: 2
  - id: geo-002
    topic: geography
    question: "What is the largest ocean on Earth?"
    choices: ["Atlantic Ocean", "Pacific Ocean", "Indian Ocean", "Arctic Ocean"]
    answer: 1
  - id: geo-003
    topic: geography
    question: "On which continent is Kenya?"
    choices: ["Asia", "Africa", "South America"]
    answer: 1
  - id: geo-004
    topic: geography
    question: "What is the capital city of Japan?"
    choices: ["Kyoto", "Osaka", "Hiroshima", "Tokyo"]
    answer: 3
  - id: geo-005
    topic: geography
    question: "What is the highest mountain on Earth above sea level?"
    choices: ["Mount Everest", "K2", "Kangchenjunga", "Mont Blanc"]
    answer: 0
  - id: geo-006
    topic: geography
    question: "Which is the largest country in the world by area?"
    choices: ["Canada", "China", "Russia", "United States"]
    answer: 2
  - id: geo-007
    topic: geography
    question: "What is the capital city of Canada?"
    choices: ["Ottawa", "Toronto", "Vancouver", "Montreal"]
    answer: 0
  - id: geo-008
    topic: geography
    question: "Which is the largest hot desert in the world?"
    choices: ["Gobi", "Kalahari", "Atacama", "Sahara"]
    answer: 3
  - id: geo-009
    topic: geography
    question: "In which country is the city of Rio de Janeiro?"
    choices: ["Argentina", "Portugal", "Brazil"]
    answer: 2
  - id: geo-010
    topic: geography
    question: "Which river flows through the centre of London?"
    choices: ["Seine", "Thames", "Danube"]
    answer: 1
  - id: geo-011
    topic: geography
    question: "Which is the smallest of the seven continents by land area?"
    choices: ["Australia", "Europe", "Antarctica"]
    answer: 0
  - id: geo-012
    topic: geography
    question: "Which European country is shaped like a boot?"
    choices: ["Greece", "Italy", "Spain", "Portugal"]
    answer: 1
  - id: geo-013
    topic: geography
    question: "In which country is the city of Marrakesh?"
    choices: ["Egypt", "Tunisia", "Morocco", "Algeria"]
    answer: 2
  - id: geo-014
    topic: geography
    question: "In which country is Mount Kilimanjaro?"
    choices: ["Kenya", "Tanzania", "Uganda", "Ethiopia"]
    answer: 1
  - id: geo-015
    topic: geography
    question: "What is the capital city of Egypt?"
    choices: ["Cairo", "Alexandria", "Luxor"]
    answer: 0
  - id: geo-016
    topic: geography
    question: "Which ocean lies between Africa and Australia?"
    choices: ["Atlantic Ocean", "Pacific Ocean", "Indian Ocean"]
    answer: 2
  - id: geo-017
    topic: geography
    question: "Which US state is made up entirely of islands?"
    choices: ["Alaska", "Florida", "Maine", "Hawaii"]
    answer: 3

  # ------------------------------------------------------------------------------ health
  - id: hea-001
    topic: health
    question: "Which organ pumps blood around the body?"
    choices: ["Liver", "Heart", "Lungs", "Kidney"]
    answer: 1
  - id: hea-002
    topic: health
    question: "Which vitamin does the skin make when it is exposed to sunlight?"
    choices: ["Vitamin A", "Vitamin C", "Vitamin D", "Vitamin K"]
    answer: 2
  - id: hea-003
    topic: health
    question: "How many bones are there in the adult human body?"
    choices: ["186", "206", "226", "256"]
    answer: 1
  - id: hea-004
    topic: health
    question: "Which organs filter the blood to produce urine?"
    choices: ["The kidneys", "The lungs", "The spleen"]
    answer: 0
  - id: hea-005
    topic: health
    question: "Which scientist discovered penicillin in 1928?"
    choices: ["Louis Pasteur", "Joseph Lister", "Alexander Fleming", "Robert Koch"]
    answer: 2
  - id: hea-006
    topic: health
    question: "What is the largest organ of the human body?"
    choices: ["The liver", "The brain", "The lungs", "The skin"]
    answer: 3
  - id: hea-007
    topic: health
    question: "Which mineral is especially important for strong bones and teeth?"
    choices: ["Iron", "Sodium", "Calcium"]
    answer: 2
  - id: hea-008
    topic: health
    question: "Which blood cells carry oxygen around the body?"
    choices: ["Red blood cells", "White blood cells", "Platelets"]
    answer: 0
  - id: hea-009
    topic: health
    question: "What is the normal human body temperature in degrees Celsius, approximately?"
    choices: ["35", "37", "39", "41"]
    answer: 1
  - id: hea-010
    topic: health
    question: "Which vitamin, found in oranges and lemons, prevents scurvy?"
    choices: ["Vitamin B12", "Vitamin D", "Vitamin C"]
    answer: 2
  - id: hea-011
    topic: health
    question: "Which is the longest bone in the human body?"
    choices: ["Femur", "Tibia", "Humerus", "Fibula"]
    answer: 0
  - id: hea-012
    topic: health
    question: "Which condition is caused by the body not making or not properly using insulin?"
    choices: ["Asthma", "Diabetes", "Arthritis", "Anaemia"]
    answer: 1
  - id: hea-013
    topic: health
    question: "How many chambers does the human heart have?"
    choices: ["Two", "Three", "Four", "Five"]
    answer: 2
  - id: hea-014
    topic: health
    question: "Which organ produces bile to help digest fats?"
    choices: ["Gallbladder", "Pancreas", "Liver"]
    answer: 2
  - id: hea-015
    topic: health
    question: "Which English doctor pioneered vaccination against smallpox using cowpox?"
    choices: ["Edward Jenner", "Jonas Salk", "Louis Pasteur", "Alexander Fleming"]
    answer: 0
  - id: hea-016
    topic: health
    question: "What kind of doctor specializes in diseases of the heart?"
    choices: ["Dermatologist", "Neurologist", "Podiatrist", "Cardiologist"]
    answer: 3
  - id: hea-017
    topic: health
    question: "What kind of doctor specializes in the care of babies and children?"
    choices: ["Paediatrician", "Geriatrician", "Orthopaedist"]
    answer: 0

  # --------------------------------------------------------------------------------- art
  - id: art-001
    topic: art
    question: "Who painted the Mona Lisa?"
    choices: ["Leonardo da Vinci", "Michelangelo", "Raphael", "Titian"]
    answer: 0
  - id: art-002
    topic: art
    question: "Who painted The Starry Night?"
    choices: ["Claude Monet", "Paul Cézanne", "Vincent van Gogh", "Paul Gauguin"]
    answer: 2
  - id: art-003
    topic: art
    question: "Which artist painted the ceiling of the Sistine Chapel?"
    choices: ["Michelangelo", "Raphael", "Sandro Botticelli"]
    answer: 0
  - id: art-004
    topic: art
    question: "Which artist founded the Cubist movement together with Georges Braque?"
    choices: ["Henri Matisse", "Salvador Dalí", "Pablo Picasso", "Joan Miró"]
    answer: 2
  - id: art-005
    topic: art
    question: "Which surrealist painted The Persistence of Memory, with its melting clocks?"
    choices: ["Joan Miró", "Salvador Dalí", "Francisco Goya"]
    answer: 1
  - id: art-006
    topic: art
    question: "Which colour do you get by mixing blue and yellow paint?"
    choices: ["Purple", "Orange", "Green"]
    answer: 2
  - id: art-007
    topic: art
    question: "Which artist carved the marble statue of David in the Accademia Gallery in Florence?"
    choices: ["Donatello", "Michelangelo", "Gian Lorenzo Bernini", "Auguste Rodin"]
    answer: 1
  - id: art-008
    topic: art
    question: "Which sculptor made the bronze statue The Thinker?"
    choices: ["Henry Moore", "Antonio Canova", "Constantin Brâncuși", "Auguste Rodin"]
    answer: 3
  - id: art-009
    topic: art
    question: "Which Dutch painter created Girl with a Pearl Earring?"
    choices: ["Rembrandt", "Johannes Vermeer", "Frans Hals"]
    answer: 1
  - id: art-010
    topic: art
    question: "In which city is the Louvre museum?"
    choices: ["London", "Madrid", "Rome", "Paris"]
    answer: 3
  - id: art-011
    topic: art
    question: "Which impressionist is famous for his many paintings of water lilies?"
    choices: ["Claude Monet", "Edgar Degas", "Pierre-Auguste Renoir", "Édouard Manet"]
    answer: 0
  - id: art-012
    topic: art
    question: "Which pop artist made the famous prints of Campbell's soup cans?"
    choices: ["Roy Lichtenstein", "Andy Warhol", "Jackson Pollock"]
    answer: 1
  - id: art-013
    topic: art
    question: "Who painted The Scream?"
    choices: ["Gustav Klimt", "Egon Schiele", "Wassily Kandinsky", "Edvard Munch"]
    answer: 3
  - id: art-014
    topic: art
    question: "Which Spanish painter created Las Meninas?"
    choices: ["El Greco", "Diego Velázquez", "Francisco Goya", "Bartolomé Esteban Murillo"]
    answer: 1
  - id: art-015
    topic: art
    question: "Which American painter was famous for dripping and pouring paint onto canvas?"
    choices: ["Mark Rothko", "Andy Warhol", "Jackson Pollock", "Edward Hopper"]
    answer: 2
  - id: art-016
    topic: art
    question: "What is a painting made on fresh, wet plaster called?"
    choices: ["Fresco", "Mosaic", "Collage", "Etching"]
    answer: 0
  - id: art-017
    topic: art
    question: "Who painted The Birth of Venus, showing the goddess standing on a shell?"
    choices: ["Caravaggio", "Sandro Botticelli", "Titian"]
    answer: 1
  - id: art-018
    topic: art
    question: "Which art movement is Claude Monet most associated with?"
    choices: ["Cubism", "Surrealism", "Impressionism", "Baroque"]
    answer: 2

  # ------------------------------------------------------------------------------- music
  - id: mus-001
    topic: music
    question: "How many strings does a standard acoustic guitar have?"
    choices: ["Four", "Five", "Six", "Seven"]
    answer: 2
  - id: mus-002
    topic: music
    question: "Which composer wrote the Moonlight Sonata?"
    choices: ["Wolfgang Amadeus Mozart", "Ludwig van Beethoven", "Johann Sebastian Bach", "Frédéric Chopin"]
    answer: 1
  - id: mus-003
    topic: music
    question: "Which band were John Lennon and Paul McCartney members of?"
    choices: ["The Rolling Stones", "Queen", "The Beatles"]
    answer: 2
  - id: mus-004
    topic: music
    question: "How many keys does a standard modern piano have?"
    choices: ["76", "88", "96", "104"]
    answer: 1
  - id: mus-005
    topic: music
    question: "Which composer wrote the opera The Magic Flute?"
    choices: ["Wolfgang Amadeus Mozart", "Giuseppe Verdi", "Richard Wagner", "Joseph Haydn"]
    answer: 0
  - id: mus-006
    topic: music
    question: "To which family of instruments does the trumpet belong?"
    choices: ["Woodwind", "Percussion", "Strings", "Brass"]
    answer: 3
  - id: mus-007
    topic: music
    question: "Which singer was known as the King of Rock and Roll?"
    choices: ["Chuck Berry", "Elvis Presley", "Little Richard", "Buddy Holly"]
    answer: 1
  - id: mus-008
    topic: music
    question: "Which composer wrote The Four Seasons violin concertos?"
    choices: ["Antonio Vivaldi", "George Frideric Handel", "Johann Sebastian Bach"]
    answer: 0
  - id: mus-009
    topic: music
    question: "Who composed the music for the ballet Swan Lake?"
    choices: ["Sergei Prokofiev", "Igor Stravinsky", "Pyotr Ilyich Tchaikovsky"]
    answer: 2
  - id: mus-010
    topic: music
    question: "How many lines does a standard musical staff have?"
    choices: ["Four", "Five", "Six"]
    answer: 1
  - id: mus-011
    topic: music
    question: "Which singer was known as the King of Pop?"
    choices: ["Michael Jackson", "Prince", "Stevie Wonder", "Elton John"]
    answer: 0
  - id: mus-012
    topic: music
    question: "What is the highest of the usual female singing voices?"
    choices: ["Alto", "Mezzo-soprano", "Soprano"]
    answer: 2
  - id: mus-013
    topic: music
    question: "Which Italian musical term tells a player to play loudly?"
    choices: ["Piano", "Forte", "Legato", "Staccato"]
    answer: 1
  - id: mus-014
    topic: music
    question: "Which composer wrote the opera Carmen?"
    choices: ["Giacomo Puccini", "Giuseppe Verdi", "Georges Bizet", "Claude Debussy"]
    answer: 2
  - id: mus-015
    topic: music
    question: "Freddie Mercury was the lead singer of which rock band?"
    choices: ["Queen", "Led Zeppelin", "Pink Floyd", "Deep Purple"]
    answer: 0
  - id: mus-016
    topic: music
    question: "Which Polish-born composer is famous for his piano nocturnes and mazurkas?"
    choices: ["Franz Liszt", "Frédéric Chopin", "Robert Schumann"]
    answer: 1
  - id: mus-017
    topic: music
    question: "Which music genre is Bob Marley most associated with?"
    choices: ["Jazz", "Country", "Blues", "Reggae"]
    answer: 3
  - id: mus-018
    topic: music
    question: "Which is the largest and lowest-pitched bowed string instrument of the orchestra?"
    choices: ["Cello", "Viola", "Double bass"]
    answer: 2
  - id: mus-019
    topic: music
    question: "Which instrument was jazz musician Louis Armstrong famous for playing?"
    choices: ["Trumpet", "Saxophone", "Trombone", "Clarinet"]
    answer: 0

  # ------------------------------------------------------------------------------ sports
  - id: spo-001
    topic: sports
    question: "How many players does each team have on the pitch in a football (soccer) match?"
    choices: ["Nine", "Ten", "Eleven", "Twelve"]
    answer: 2
  - id: spo-002
    topic: sports
    question: "How often are the Summer Olympic Games normally held?"
    choices: ["Every two years", "Every four years", "Every five years"]
    answer: 1
  - id: spo-003
    topic: sports
    question: "In which sport do players hit a shuttlecock over a net?"
    choices: ["Tennis", "Squash", "Badminton", "Table tennis"]
    answer: 2
  - id: spo-004
    topic: sports
    question: "How many interlocking rings are there on the Olympic flag?"
    choices: ["Four", "Five", "Six", "Seven"]
    answer: 1
  - id: spo-005
    topic: sports
    question: "In which sport can a batter hit a home run?"
    choices: ["Baseball", "Cricket", "Rugby"]
    answer: 0
  - id: spo-006
    topic: sports
    question: "Which country hosted the first modern Olympic Games in 1896?"
    choices: ["France", "United Kingdom", "United States", "Greece"]
    answer: 3
  - id: spo-007
    topic: sports
    question: "About how many kilometres long is a marathon?"
    choices: ["35", "50", "42", "21"]
    answer: 2
  - id: spo-008
    topic: sports
    question: "In tennis, what word is used for a score of zero?"
    choices: ["Nil", "Love", "Duck"]
    answer: 1
  - id: spo-009
    topic: sports
    question: "Which sport is played at the Wimbledon Championships?"
    choices: ["Tennis", "Golf", "Cricket", "Polo"]
    answer: 0
  - id: spo-010
    topic: sports
    question: "How many points is a touchdown worth in American football?"
    choices: ["Three", "Seven", "Two", "Six"]
    answer: 3
  - id: spo-011
    topic: sports
    question: "In golf, what is a score of one under par on a hole called?"
    choices: ["Eagle", "Bogey", "Birdie", "Albatross"]
    answer: 2
  - id: spo-012
    topic: sports
    question: "How many players from each team are on a basketball court at one time?"
    choices: ["Five", "Six", "Seven"]
    answer: 0
  - id: spo-013
    topic: sports
    question: "In which sport do players knock down ten pins with a heavy ball?"
    choices: ["Bowling", "Golf", "Archery", "Darts"]
    answer: 0
  - id: spo-014
    topic: sports
    question: "What colour is the jersey worn by the overall leader of the Tour de France?"
    choices: ["Green", "White", "Yellow", "Pink"]
    answer: 2
  - id: spo-015
    topic: sports
    question: "How many holes are played in a standard round of golf?"
    choices: ["9", "12", "18", "21"]
    answer: 2
  - id: spo-016
    topic: sports
    question: "In which sport do players score a try by grounding the ball behind the goal line?"
    choices: ["Baseball", "Rugby", "Ice hockey"]
    answer: 1
  - id: spo-017
    topic: sports
    question: "What is the highest score possible with three darts in a single turn?"
    choices: ["150", "180", "200"]
    answer: 1
  - id: spo-018
    topic: sports
    question: "Which sport's champions are awarded the Stanley Cup?"
    choices: ["Basketball", "Baseball", "American football", "Ice hockey"]
    answer: 3
  - id: spo-019
    topic: sports
    question: "Which Japanese martial art has a name meaning the gentle way?"
    choices: ["Judo", "Taekwondo", "Kung fu", "Karate"]
    answer: 0

  # ------------------------------------------------------------------------------ cinema
  - id: cin-001
    topic: cinema
    question: "Who directed the 1993 film Jurassic Park?"
    choices: ["Steven Spielberg", "James Cameron", "George Lucas", "Ridley Scott"]
    answer: 0
  - id: cin-002
    topic: cinema
    question: "In which film saga do Luke Skywalker and Darth Vader appear?"
    choices: ["Star Trek", "Dune", "Star Wars"]
    answer: 2
  - id: cin-003
    topic: cinema
    question: "Who directed the 1997 film Titanic?"
    choices: ["James Cameron", "Steven Spielberg", "Martin Scorsese"]
    answer: 0
  - id: cin-004
    topic: cinema
    question: "Which silent film star played the character known as the Tramp?"
    choices: ["Buster Keaton", "Harold Lloyd", "Charlie Chaplin"]
    answer: 2
  - id: cin-005
    topic: cinema
    question: "What is the golden statuette of the Academy Awards popularly called?"
    choices: ["Emmy", "Grammy", "Tony", "Oscar"]
    answer: 3
  - id: cin-006
    topic: cinema
    question: "Which fictional British secret agent has the code number 007?"
    choices: ["Jason Bourne", "James Bond", "Ethan Hunt", "Jack Ryan"]
    answer: 1
  - id: cin-007
    topic: cinema
    question: "Who directed the 1960 thriller Psycho?"
    choices: ["Alfred Hitchcock", "Orson Welles", "Billy Wilder", "Stanley Kubrick"]
    answer: 0
  - id: cin-008
    topic: cinema
    question: "In The Wizard of Oz, what is the name of Dorothy's dog?"
    choices: ["Rex", "Benji", "Toto"]
    answer: 2
  - id: cin-009
    topic: cinema
    question: "Which animation studio made the film Toy Story?"
    choices: ["DreamWorks", "Studio Ghibli", "Pixar", "Aardman"]
    answer: 2
  - id: cin-010
    topic: cinema
    question: "Which Japanese director made the animated film Spirited Away?"
    choices: ["Akira Kurosawa", "Hayao Miyazaki", "Isao Takahata"]
    answer: 1
  - id: cin-011
    topic: cinema
    question: "In which country is the Cannes Film Festival held?"
    choices: ["Italy", "Spain", "Monaco", "France"]
    answer: 3
  - id: cin-012
    topic: cinema
    question: "In The Lion King, what is the name of Simba's father?"
    choices: ["Mufasa", "Scar", "Rafiki"]
    answer: 0
  - id: cin-013
    topic: cinema
    question: "Which actor played Jack Dawson in the 1997 film Titanic?"
    choices: ["Brad Pitt", "Leonardo DiCaprio", "Matt Damon", "Johnny Depp"]
    answer: 1
  - id: cin-014
    topic: cinema
    question: "In which film series does the wizard Gandalf appear?"
    choices: ["Harry Potter", "The Chronicles of Narnia", "The Lord of the Rings"]
    answer: 2
  - id: cin-015
    topic: cinema
    question: "Who directed the 1972 film The Godfather?"
    choices: ["Martin Scorsese", "Francis Ford Coppola", "Brian De Palma", "Sergio Leone"]
    answer: 1
  - id: cin-016
    topic: cinema
    question: "Who directed the 1994 film Pulp Fiction?"
    choices: ["Guy Ritchie", "David Fincher", "Danny Boyle", "Quentin Tarantino"]
    answer: 3
  - id: cin-017
    topic: cinema
    question: "In the film Finding Nemo, what kind of fish is Nemo?"
    choices: ["Goldfish", "Angelfish", "Clownfish", "Pufferfish"]
    answer: 2
  - id: cin-018
    topic: cinema
    question: "Which actress played Holly Golightly in Breakfast at Tiffany's?"
    choices: ["Audrey Hepburn", "Marilyn Monroe", "Grace Kelly", "Katharine Hepburn"]
    answer: 0
  - id: cin-019
    topic: cinema
    question: "Which actor played Indiana Jones in Raiders of the Lost Ark?"
    choices: ["Tom Selleck", "Kurt Russell", "Harrison Ford", "Mel Gibson"]
    answer: 2
  - id: cin-020
    topic: cinema
    question: "Which 1975 Steven Spielberg film is about a giant shark attacking a beach town?"
    choices: ["Jaws", "The Abyss", "Orca"]
    answer: 0
